#!/usr/bin/env bash
# grantraj generate's stepping against LAMMPS (Debian lmp) on the paper's scene, side by
# side in rounds (bench/README.md section 6). One core: both codes pinned to the same CPU,
# each CPU in turn (this VM's two cores can differ by 1.6x in memory-bound code); two
# cores: LAMMPS 2 ranks, grantraj 2 threads, both on CPUs 0 and 1.
#   bench/generator_speed.sh [--steps 20000] [--rounds 3] [--prep 100000] [--scene datasets/scenes/phi0.57_en0.7.toml]
#                            [--isa default|avx2|avx512] [--no-e2e]
# Both start from the same prepared state (grantraj's packing sheared --prep steps, cached);
# LAMMPS gets it through a data file, without contact history (it rebuilds it in a few steps).
# End to end, each round also times whole processes as users run them, 1 core on CPU 0
# and 2 cores, over the same --steps: `grantraj generate` (a frame every
# run.snapshot_every steps with its observables into the H5MD file) resuming from its own
# checkpoint after --prep steps of preparation (the same strain from the same packing),
# against `lmp` on the prepared state's deck with the dump and observables of
# lammps-deck's production (--no-e2e: not run). --isa sets GRANTRAJ_ISA for grantraj (by default the widest path the CPU has).
# spin_us, each round: bench_sync_cost's SpinBarrier on CPUs 0 and 1 just before the
# 2-core runs: a VM's two cores can be near or far apart for minutes at a time, and two
# threads pay far cores more than two MPI ranks do (bench/README.md section 6).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
steps=20000 rounds=3 prep=100000 scene=$root/datasets/scenes/phi0.57_en0.7.toml e2e=1
bench=${GRANTRAJ_BENCH_BIN:-$root/build-bench/bench/bench_generator_speed}
grantraj=${GRANTRAJ_BIN:-$(dirname "$bench")/../tools/grantraj}
while [ $# -gt 0 ]; do
  case $1 in
    --steps) steps=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --scene) scene=$2; shift 2 ;;
    --prep) prep=$2; shift 2 ;;
    --isa) export GRANTRAJ_ISA=$2; shift 2 ;;
    --no-e2e) e2e=0; shift ;;
    *) echo "usage: $0 [--steps N] [--rounds R] [--prep STEPS] [--scene FILE] [--isa ISA] [--no-e2e]" >&2; exit 2 ;;
  esac
done
work=${TMPDIR:-/tmp}/grantraj-bench/generator
mkdir -p "$work"
tmp=$(mktemp -d "$work/run.XXXXXX")  # this run's own files
trap 'rm -rf "$tmp"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
"$bench" --scene "$scene" --prep "$prep" --steps 1 --write-deck "$work/deck-$steps" >/dev/null
# The deck above runs 1 step; rewrite its run length.
sed -i "s/^run 1 .*/run $steps/" "$work/deck-$steps/in.lammps"
lammps() {  # ranks cpus -> "atom-steps/s peakRSS_MB"
  (cd "$work/deck-$steps" && /usr/bin/time -f "%M" -o time.txt taskset -c "$2" mpirun -np "$1" --bind-to none lmp -in in.lammps -log log.txt -screen none >/dev/null)
  local loop n
  loop=$(awk '/^Loop time of/ {print $4; print $12}' "$work/deck-$steps/log.txt" | tr '\n' ' ')
  set -- $loop
  awk -v t="$1" -v n="$2" -v s="$steps" -v m="$(cat "$work/deck-$steps/time.txt")" 'BEGIN {printf "%.4g %.1f", n*s/t, m/1024}'
}
ours() {  # threads cpus -> "atom-steps/s peakRSS_MB"
  OMP_NUM_THREADS=$1 /usr/bin/time -f "%M" -o "$work/time.txt" taskset -c "$2" "$bench" --scene "$scene" --prep "$prep" --steps "$steps" --threads "$1" >"$work/ours.txt"
  awk -v m="$(cat "$work/time.txt")" '{for (i = 1; i <= NF; ++i) if ($(i) == "atom-steps/s") r = $(i-1)} END {printf "%s %.1f", r, m/1024}' "$work/ours.txt"
}
seconds() {  # command... -> its wall seconds
  /usr/bin/time -f "%e" -o "$tmp/wall.txt" "$@" >/dev/null
  cat "$tmp/wall.txt"
}
if [ "$e2e" = 1 ]; then
  # The prepared state's deck again, with frames (the same --prep steps, from the cache).
  deck=$tmp/e2e-deck
  "$bench" --scene "$scene" --prep "$prep" --steps 1 --write-deck "$deck" --deck-frames >/dev/null
  sed -i "s/^run 1 .*/run $steps/" "$deck/in.lammps"
  # generate's own preparation of --prep steps (prep_strain in the scene's units), stopped
  # by SIGTERM at its checkpoint there, so that each timed run resumes from it.
  rate=$(awk -F= '/^[ \t]*shear_rate[ \t]*=/ {print $2 + 0; exit}' "$scene")
  dt=$(awk -F= '/^[ \t]*dt[ \t]*=/ {print $2 + 0; exit}' "$scene")
  e2e_set=(--set "run.prep_strain=$(awk -v n="$prep" -v r="${rate:-1e-3}" -v d="${dt:-0.02}" 'BEGIN {printf "%.17g", n * r * d}')"
           --set "run.prod_strain=$(awk -v n="$steps" -v r="${rate:-1e-3}" -v d="${dt:-0.02}" 'BEGIN {printf "%.17g", n * r * d}')"
           --set "run.checkpoint_every=$prep")
  start=$tmp/e2e-start
  mkdir "$start"
  "$grantraj" generate "$scene" "${e2e_set[@]}" -q -o "$start/run.h5" 2>"$start/stderr.txt" &
  pid=$!
  while [ ! -f "$start/run.h5.ckpt" ] && kill -0 "$pid" 2>/dev/null; do sleep 0.1; done
  kill -TERM "$pid" 2>/dev/null || true
  wait "$pid" || true
  # It stops some steps later, past the first frame: LAMMPS runs as many steps fewer, so
  # that both write the same frames over the same steps.
  stop=$(awk '{for (i = 1; i < NF; ++i) if ($i == "step") {print $(i + 1); exit}}' "$start/stderr.txt")
  [ -f "$start/run.h5.ckpt" ] && [ -n "$stop" ] || { echo "$0: generate wrote no checkpoint at step $prep" >&2; exit 1; }
  e2e_steps=$((steps - (stop - prep)))
  sed -i "s/^run $steps\b.*/run $e2e_steps/" "$deck/in.lammps"
fi
e2e_lmp() {  # ranks cpus -> seconds
  (cd "$deck" && rm -f dump.lammps && seconds taskset -c "$2" mpirun -np "$1" --bind-to none lmp -in in.lammps -log log.txt -screen none)
}
e2e_ours() {  # threads cpus -> seconds
  rm -f "$tmp"/e2e.h5*
  cp "$start/run.h5.ckpt" "$tmp/e2e.h5.ckpt"
  cp "$start/run.h5.part" "$tmp/e2e.h5.part"
  OMP_NUM_THREADS=$1 seconds taskset -c "$2" "$grantraj" generate "$scene" "${e2e_set[@]}" --resume --threads "$1" -q -o "$tmp/e2e.h5"
}
sync=$(dirname "$bench")/bench_sync_cost
spin() {  # -> the SpinBarrier's microseconds on CPUs 0,1 (a cache line's round trip between the cores)
  if [ -x "$sync" ]; then taskset -c 0,1 "$sync" --reps 20000 --rounds 1 | awk 'NR == 2 {print $5}'; else echo -; fi
}
e2e_rows=
printf "%-6s %-9s %-9s %-9s %-9s %-9s %-9s %-7s %-7s %-7s %-7s %-7s %-7s\n" round lmp_1@0 ours_1@0 lmp_1@1 ours_1@1 lmp_2 ours_2 ratio@0 ratio@1 ratio_2 rss_lmp rss_ours spin_us
for r in $(seq "$rounds"); do
  read -r a0 ma <<<"$(lammps 1 0)"
  read -r b0 mb <<<"$(ours 1 0)"
  read -r a1 _ <<<"$(lammps 1 1)"
  read -r b1 _ <<<"$(ours 1 1)"
  sp=$(spin)
  read -r a2 _ <<<"$(lammps 2 0,1)"
  read -r b2 _ <<<"$(ours 2 0,1)"
  awk -v r="$r" -v a0="$a0" -v b0="$b0" -v a1="$a1" -v b1="$b1" -v a2="$a2" -v b2="$b2" -v ma="$ma" -v mb="$mb" -v sp="$sp" \
    'BEGIN {printf "%-6s %-9.3g %-9.3g %-9.3g %-9.3g %-9.3g %-9.3g %-7.2f %-7.2f %-7.2f %-7.1f %-7.1f %-7s\n", r, a0, b0, a1, b1, a2, b2, b0/a0, b1/a1, b2/a2, ma, mb, sp}' |
    tee -a "$tmp/rows.txt"
  if [ "$e2e" = 1 ]; then
    l1=$(e2e_lmp 1 0) o1=$(e2e_ours 1 0) l2=$(e2e_lmp 2 0,1) o2=$(e2e_ours 2 0,1)
    e2e_rows+=$(awk -v r="$r" -v l1="$l1" -v o1="$o1" -v l2="$l2" -v o2="$o2" \
      'BEGIN {printf "%-6s %-8.2f %-8.2f %-8.2f %-8.2f %-7.2f %-7.2f\n", r, l1, o1, l2, o2, l1/o1, l2/o2}')$'\n'
  fi
done
median() {  # column numbers... of rows.txt -> "median (min-max)" over all of them
  for c in "$@"; do awk -v c="$c" '{print $c}' "$tmp/rows.txt"; done | sort -g |
    awk '{v[NR] = $1} END {printf "%.2f (%.2f-%.2f)", (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2, v[1], v[NR]}'
}
load=$(cut -d' ' -f1-3 /proc/loadavg)
echo "atom-steps/s; ratio = grantraj / LAMMPS (@c: both on CPU c, 1 thread vs 1 rank; _2: 2 threads vs 2 MPI ranks on CPUs 0,1); peak RSS in MB of a 1-core run; spin_us: a SpinBarrier on CPUs 0,1 before the 2-core runs ($(uname -n), isa ${GRANTRAJ_ISA:-auto}, load $load)"
echo "stepping ratio, median (range): 1 core $(median 8 9), 2 cores $(median 10)"
if [ "$e2e" = 1 ]; then
  rm "$tmp/rows.txt"
  echo
  printf "%-6s %-8s %-8s %-8s %-8s %-7s %-7s\n" round lmp_1 ours_1 lmp_2 ours_2 e2e_1 e2e_2
  printf "%s" "$e2e_rows" | tee "$tmp/rows.txt"
  echo "end to end: seconds of whole processes over $e2e_steps steps after $stop, frames every run.snapshot_every steps; e2e = lmp / generate --resume (1 core on CPU 0, 2 cores on CPUs 0,1) (isa ${GRANTRAJ_ISA:-auto}, load $(cut -d' ' -f1-3 /proc/loadavg))"
  echo "end-to-end ratio, median (range): 1 core $(median 6), 2 cores $(median 7)"
fi
