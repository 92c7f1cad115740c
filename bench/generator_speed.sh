#!/usr/bin/env bash
# grantraj generate's stepping against LAMMPS (Debian lmp) on the paper's scene, side by
# side in rounds (bench/README.md section 6). One core: both codes pinned to the same CPU,
# each CPU in turn (this VM's two cores can differ by 1.6x in memory-bound code); two
# cores: LAMMPS 2 ranks, grantraj 2 threads, both on CPUs 0 and 1.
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
printf "%-6s %-9s %-9s %-9s %-9s %-9s %-9s %-7s %-7s %-7s %-7s %-7s\n" round lmp_1@0 ours_1@0 lmp_1@1 ours_1@1 lmp_2 ours_2 ratio@0 ratio@1 ratio_2 rss_lmp rss_ours
for r in $(seq "$rounds"); do
  read -r a0 ma <<<"$(lammps 1 0)"
  read -r b0 mb <<<"$(ours 1 0)"
  read -r a1 _ <<<"$(lammps 1 1)"
  read -r b1 _ <<<"$(ours 1 1)"
  read -r a2 _ <<<"$(lammps 2 0,1)"
  read -r b2 _ <<<"$(ours 2 0,1)"
  awk -v r="$r" -v a0="$a0" -v b0="$b0" -v a1="$a1" -v b1="$b1" -v a2="$a2" -v b2="$b2" -v ma="$ma" -v mb="$mb" \
    'BEGIN {printf "%-6s %-9.3g %-9.3g %-9.3g %-9.3g %-9.3g %-9.3g %-7.2f %-7.2f %-7.2f %-7.1f %-7.1f\n", r, a0, b0, a1, b1, a2, b2, b0/a0, b1/a1, b2/a2, ma, mb}'
done
echo "atom-steps/s; ratio = grantraj / LAMMPS (@c: both on CPU c, 1 thread vs 1 rank; _2: 2 threads vs 2 MPI ranks on CPUs 0,1); peak RSS in MB of a 1-core run ($(uname -n), load $(cut -d' ' -f1-3 /proc/loadavg))"
