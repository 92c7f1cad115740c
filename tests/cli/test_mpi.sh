#!/usr/bin/env bash
# The analyses under `mpirun -np 2` (docs/scaling.md): msd-tensor, vpdf, spectrum,
# integral-length and q6 give one process's results to the bit (every /analysis dataset,
# compared with h5py), each rank reads its share only (the counters GRANTRAJ_RANK_STATS=1
# prints), the provenance names the ranks, pipes and one-process tools are refused
# (exit 2), and a bad frame on one rank ends the whole job (exit 1, no hang).
# usage: test_mpi.sh GRANTRAJ SOURCE_DIR GRANTRAJ_MPI PART, PART a tool or `refusals`
# (one CTest test each, a few seconds: MPI_Init alone costs ~0.6 s a run here);
# exit 77 (skipped) without MPI.
set -u
source "$(dirname "$0")/harness.sh"
PY=/usr/bin/python3
if [[ ${3:-OFF} != ON ]] || ! command -v mpirun >/dev/null; then
  echo "skipped: built without GRANTRAJ_MPI or no mpirun"
  exit 77
fi
# OpenMPI refuses root unless told; -np 2 on fewer cores needs --oversubscribe.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
# OpenMPI's own allocations outlive MPI_Finalize: not grantraj's leaks (ASan pass).
export ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0
MPI=(mpirun -np 2 --oversubscribe)

# 225 grains, 276 frames, 0.7 s; and its non-affine displacements for msd-tensor.
"$G" generate -q "$SRC/tests/data/scene_small.toml" -o "$T/run.h5" || { echo "generate failed"; exit 1; }
"$G" unshear -q "$T/run.h5" -o "$T/u.h5" || { echo "unshear failed"; exit 1; }
GRAINS=225 FRAMES=276

# The same dataset names and bits under /analysis; the -np 2 record names 2 ranks and
# promises bitwise equality.
cat >"$T/same.py" <<'EOF'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
def names(f):
    out = []
    f["analysis"].visititems(lambda n, o: out.append(n) if isinstance(o, h5py.Dataset) else None)
    return sorted(out)
if names(a) != names(b) or not names(a): print("datasets differ:", names(a), names(b))
for n in names(a):
    x, y = a["analysis/" + n][()], b["analysis/" + n][()]
    if x.dtype != y.dtype or x.shape != y.shape or x.tobytes() != y.tobytes(): print("not bitwise:", n)
rec = b["parameters/provenance"]
last = rec[str(len(rec) - 1)]
if last.attrs.get("ranks") != 2: print("provenance ranks:", last.attrs.get("ranks"))
if "bitwise" not in str(last.attrs.get("parallel", "")): print("provenance parallel:", last.attrs.get("parallel"))
if "ranks" in a["parameters/provenance"][str(len(rec) - 1)].attrs: print("one process's record names ranks")
EOF
# shares COUNTER TOTAL ERRFILE: two ranks' counts of COUNTER, both > 0, summing to TOTAL.
shares() {
  local counts
  counts=$(grep -oE "^grantraj rank [01]/2: .*$1=[0-9]+" "$3" | grep -oE "$1=[0-9]+" | cut -d= -f2 | tr '\n' ' ')
  read -r c0 c1 <<<"$counts"
  if [[ -n ${c1:-} && $c0 -gt 0 && $c1 -gt 0 && $((c0 + c1)) -eq $2 ]]; then ok; else bad "$1: ranks read '$counts', expected two shares of $2"; fi
}
# compare DESC COUNTER TOTAL INPUT TOOL ARGS...: one process, then -np 2.
compare() {
  local desc=$1 counter=$2 total=$3 input=$4
  shift 4
  "$G" "$@" -q --threads 1 "$input" -o "$T/one.h5" 2>"$T/err1" || { bad "$desc, one process: $(cat "$T/err1")"; return; }
  if ! GRANTRAJ_RANK_STATS=1 "${MPI[@]}" "$G" "$@" -q --threads 1 "$input" -o "$T/two.h5" 2>"$T/err2"; then
    bad "$desc, -np 2: $(cat "$T/err2")"
    return
  fi
  local out
  out=$("$PY" "$T/same.py" "$T/one.h5" "$T/two.h5" 2>&1)
  if [[ -z $out ]]; then ok; else bad "$desc: $out"; fi
  shares "$counter" "$total" "$T/err2"
}

GF=$((GRAINS * FRAMES))
case ${4:-} in
  msd-tensor)
    # 100K holds 7-particle blocks: 33 blocks dealt out to the two ranks in turn; the
    # diameter bins are a second pass over the particles.
    compare "msd-tensor" particle_frames_read $((2 * GF)) "$T/u.h5" msd-tensor --blocks 2 --fit-strain 0.1,0.3 \
      --memory 100K --diameter-bins 3 ;;
  vpdf)  # every frame twice (sigma, then the PDFs); dv from velocity and position
    compare "vpdf" grain_frames_read $((2 * GF)) "$T/run.h5" vpdf --region 1,5 ;;
  spectrum)
    compare "spectrum" grain_frames_read $GF "$T/u.h5" spectrum --shells mode-mean ;;
  integral-length)
    compare "integral-length" grain_frames_read $GF "$T/u.h5" integral-length ;;
  q6)
    compare "q6" position_frames_read $GF "$T/run.h5" q6 ;;
  refusals)
    # Exit 2 and one message; nothing written.
    expect 2 'stdin reaches rank 0 only' "a pipe as input" -- bash -c "${MPI[*]} $G vpdf - -o $T/x.h5 < $T/run.h5"
    expect 2 'use -o FILE' "stdout as output" -- "${MPI[@]}" "$G" q6 "$T/run.h5"
    expect 2 'runs as one process' "unshear under mpirun" -- "${MPI[@]}" "$G" unshear "$T/run.h5" -o "$T/x.h5"
    no_output "$T/x.h5" "refused runs"
    # A bad frame in rank 1's share (frame 200 of 276): rank 1 fails while rank 0 waits
    # in the gather; the job must end with exit 1 and rank 1's message, not hang.
    cp "$T/run.h5" "$T/bad.h5"
    "$PY" -c "import h5py; f = h5py.File('$T/bad.h5', 'r+'); f['particles/all/position/value'][200, 5, 0] = float('nan')"
    expect 1 'rank 1.*not finite.*frame 200' "a bad frame on one rank" -- timeout 60 "${MPI[@]}" "$G" spectrum "$T/bad.h5" -o "$T/x.h5"
    no_output "$T/x.h5" "the failed job" ;;
  *) bad "unknown part '${4:-}'" ;;
esac
finish
