#!/usr/bin/env bash
# grantraj generate's stepping against LAMMPS (Debian lmp) on the paper's scene, side by
# side in rounds (bench/README.md section 5):
#   bench/generator_speed.sh [--steps 20000] [--rounds 3] [--prep 100000] [--scene datasets/scenes/phi0.57_en0.7.toml]
# Both start from the same prepared state (grantraj's packing sheared --prep steps, cached);
# LAMMPS gets it through a data file, without contact history (it rebuilds it in a few steps).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
steps=20000 rounds=3 prep=100000 scene=$root/datasets/scenes/phi0.57_en0.7.toml
bench=${GRANTRAJ_BENCH_BIN:-$root/build-bench/bench/bench_generator_speed}
while [ $# -gt 0 ]; do
  case $1 in
    --steps) steps=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --scene) scene=$2; shift 2 ;;
    --prep) prep=$2; shift 2 ;;
    *) echo "usage: $0 [--steps N] [--rounds R] [--prep STEPS] [--scene FILE]" >&2; exit 2 ;;
  esac
done
work=${TMPDIR:-/tmp}/grantraj-bench/generator
mkdir -p "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
"$bench" --scene "$scene" --prep "$prep" --steps 1 --write-deck "$work/deck-$steps" >/dev/null
# The deck above runs 1 step; rewrite its run length.
sed -i "s/^run 1 .*/run $steps/" "$work/deck-$steps/in.lammps"
lammps() {  # ranks -> "atom-steps/s peakRSS_MB"
  (cd "$work/deck-$steps" && /usr/bin/time -f "%M" -o time.txt mpirun -np "$1" --oversubscribe lmp -in in.lammps -log log.txt -screen none >/dev/null)
  local loop n
  loop=$(awk '/^Loop time of/ {print $4; print $12}' "$work/deck-$steps/log.txt" | tr '\n' ' ')
  set -- $loop
  awk -v t="$1" -v n="$2" -v s="$steps" -v m="$(cat "$work/deck-$steps/time.txt")" 'BEGIN {printf "%.4g %.1f", n*s/t, m/1024}'
}
ours() {  # threads -> "atom-steps/s peakRSS_MB"
  OMP_NUM_THREADS=$1 /usr/bin/time -f "%M" -o "$work/time.txt" "$bench" --scene "$scene" --prep "$prep" --steps "$steps" --threads "$1" >"$work/ours.txt"
  awk -v m="$(cat "$work/time.txt")" '{for (i = 1; i <= NF; ++i) if ($(i) == "atom-steps/s") r = $(i-1)} END {printf "%s %.1f", r, m/1024}' "$work/ours.txt"
}
printf "%-6s %-10s %-10s %-10s %-10s %-8s %-8s %-8s %-8s\n" round lmp_1 ours_1 lmp_2 ours_2 ratio_1 ratio_2 rss_lmp1 rss_ours1
for r in $(seq "$rounds"); do
  read -r l1 ml1 <<<"$(lammps 1)"
  read -r o1 mo1 <<<"$(ours 1)"
  read -r l2 ml2 <<<"$(lammps 2)"
  read -r o2 mo2 <<<"$(ours 2)"
  awk -v r="$r" -v l1="$l1" -v o1="$o1" -v l2="$l2" -v o2="$o2" -v ml1="$ml1" -v mo1="$mo1" \
    'BEGIN {printf "%-6s %-10.4g %-10.4g %-10.4g %-10.4g %-8.2f %-8.2f %-8.1f %-8.1f\n", r, l1, o1, l2, o2, o1/l1, o2/l2, ml1, mo1}'
done
echo "atom-steps/s; ratio = grantraj / LAMMPS (1 core: 1 thread vs 1 rank; 2 cores: 2 threads vs 2 MPI ranks); peak RSS in MB ($(uname -n), load $(cut -d' ' -f1-3 /proc/loadavg))"
