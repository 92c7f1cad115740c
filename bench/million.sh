#!/usr/bin/env bash
# A million grains through the chain (docs/scaling.md): the paper's phi = 0.57, e_n = 0.7
# scene at L = 100 (about 1.08e6 grains), 101 frames a few steps apart (the cost of an
# analysis depends on the grains and frames, not on how far apart the frames are), then
#   unshear | vpdf | msd-tensor | ktcompare   (pipes, one process a stage)
#   spectrum, integral-length, q6 --every 10  (from the files; q6 costs ~3 us a grain-frame,
#                                             so every 10th frame: its grain-frames/s counts those)
#   vpdf, msd-tensor, spectrum, integral-length, q6 at mpirun -np 1 and -np 2
# (bench/README.md section 10 has the latest table; docs/scaling.md reads it)
# with wall time, CPU, peak RSS and grain-frames/s per stage, as one Markdown table.
# --lammps runs the scene in LAMMPS (lammps-deck, mpirun -np 2 lmp) and imports its dump
# instead of generating it.
#
# usage: bench/million.sh [--grantraj build/tools/grantraj] [--work /var/tmp/grantraj-million]
#          [--L 100] [--every 2] [--frames 101] [--lammps]
# Needs about 3 x 2.6 GB of disk in --work at L = 100 (the trajectory, the unsheared copy,
# the pipe's spools) and /usr/bin/time. A trajectory already in --work is reused.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
G=$repo/build/tools/grantraj W=/var/tmp/grantraj-million L=100 every=2 frames=101 lammps=0
while (($#)); do
  case $1 in
    --grantraj) G=$(realpath "$2"); shift ;;
    --work) W=$2; shift ;;
    --L) L=$2; shift ;;
    --every) every=$2; shift ;;
    --frames) frames=$2; shift ;;
    --lammps) lammps=1 ;;
    *) echo "million.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
mkdir -p "$W"
cd "$W"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
strain=$(awk -v f="$frames" -v e="$every" 'BEGIN { printf "%.10g", (f - 1) * e * 0.001 * 0.02 }')
# D's window: lag strain 0.1..0.2 of the run in 2 blocks (the cost does not depend on it)
msd=(--blocks 2 --fit-strain "$(awk -v s="$strain" 'BEGIN { printf "%.6g,%.6g", 0.05 * s, 0.1 * s }')")
scene=(--set "box.L=$L" --set run.prep_strain=0 --set "run.snapshot_every=$every"
  --set "run.prod_strain=$strain" --set run.checkpoint_every=0)
S=$repo/datasets/scenes/phi0.57_en0.7.toml
T=/usr/bin/time
TF="%e %U %S %M"
rows=()
# row NAME TIMEFILE GRAIN_FRAMES: one table row from /usr/bin/time's "wall user sys rss_kb".
row() {
  rows+=("$(awk -v name="$1" -v gf="$3" '{ printf "| %s | %.2f | %.2f | %d | %.2f |", name, $1, $2 + $3, $4 / 1024, gf / $1 / 1e6 }' "$2")")
}
if [[ ! -e run.h5 ]]; then
  if ((lammps)); then
    "$G" lammps-deck "$S" "${scene[@]}" -o deck --force
    (cd deck && $T -f "$TF" -o ../t_lammps mpirun -np 2 lmp -in in.lammps -log none -screen none)
    $T -f "$TF" -o t_import "$G" import-lammps -q deck/dump.lammps -o run.h5
  else
    $T -f "$TF" -o t_generate "$G" generate -q --threads 2 "$S" "${scene[@]}" -o run.h5
  fi
fi
N=$("$G" show run.h5 | sed -n 's/^trajectory: \([0-9]*\) particles, \([0-9]*\) frames$/\1 \2/p')
read -r n t <<<"$N"
gf=$((n * t))
echo "# $(date -u +%FT%TZ) $(uname -n), $(nproc) cores, $n grains x $t frames, load $(cut -d' ' -f1-3 /proc/loadavg)"
[[ -e t_generate ]] && row "generate (2 threads, incl. packing)" t_generate $gf
[[ -e t_lammps ]] && row "LAMMPS mpirun -np 2" t_lammps $gf
[[ -e t_import ]] && row "import-lammps" t_import $gf
sync
$T -f "$TF" -o t_unshear "$G" unshear -q run.h5 |
  $T -f "$TF" -o t_vpdf "$G" vpdf -q |
  $T -f "$TF" -o t_msd "$G" msd-tensor -q "${msd[@]}" |
  $T -f "$TF" -o t_kt "$G" ktcompare -q -o chain.h5
for s in unshear vpdf msd kt; do row "pipe: $s" t_$s $gf; done
"$G" unshear -q run.h5 -o u.h5
for tool in spectrum integral-length; do
  $T -f "$TF" -o "t_$tool" "$G" "$tool" -q u.h5 -o "$tool.h5"
  row "file: $tool" "t_$tool" $gf
done
q6f=$((n * ((t + 9) / 10)))
$T -f "$TF" -o t_q6 "$G" q6 -q --every 10 run.h5 -o q6.h5
row "file: q6 --every 10" t_q6 $q6f
for np in 1 2; do
  for tool in vpdf msd-tensor spectrum integral-length q6; do
    in=(u.h5)
    [[ $tool == q6 ]] && in=(run.h5 --every 10)
    [[ $tool == msd-tensor ]] && in=(u.h5 "${msd[@]}")
    # the job's wall; each rank's peak RSS (the largest is reported)
    t0=$(date +%s.%N)
    mpirun -np "$np" --oversubscribe $T -f "$TF" -a -o "t_np${np}_$tool" "$G" "$tool" -q --threads 1 "${in[@]}" \
      -o "np${np}_$tool.h5"
    t1=$(date +%s.%N)
    cpu=$(awk '{c += $2 + $3} END {print c}' "t_np${np}_$tool")
    rss=$(awk '{if ($4 > m) m = $4} END {print int(m / 1024)}' "t_np${np}_$tool")
    wall=$(echo "$t1 - $t0" | bc)
    g=$gf
    [[ $tool == q6 ]] && g=$q6f
    rows+=("$(awk -v np="$np" -v t="$tool" -v w="$wall" -v c="$cpu" -v r="$rss" -v gf="$g" \
      'BEGIN { printf "| mpirun -np %d %s | %.2f | %.2f | %d per rank | %.2f |", np, t, w, c, r, gf / w / 1e6 }')")
  done
done
echo "| stage | wall s | CPU s | peak RSS MB | 10^6 grain-frames/s |"
echo "|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
du -h run.h5 u.h5 | sed 's/^/# /'
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
