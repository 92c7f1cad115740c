#!/usr/bin/env bash
# The generator's and LAMMPS's peak memory per grain and stepping speed against N
# (issue 28 item 3; bench/README.md section 9). For each L: grantraj's packing of the
# scene, then STEPS steps of production (no preparation) by `grantraj generate` at 1 and
# 2 threads and by LAMMPS (Debian lmp) from `lammps-deck`'s deck of the same packing at 1
# and 2 ranks. Peak RSS by /usr/bin/time (LAMMPS: of mpirun's children, the largest rank);
# atom-steps/s from generate's "stepping" time and LAMMPS's Loop time.
#   bench/generator_memory.sh [--steps 200] [--L "20 40"] [--scene FILE] [--grantraj BIN]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
steps=200 sizes="20 40" scene=$root/datasets/scenes/phi0.57_en0.7.toml grantraj=$root/build/tools/grantraj
while [ $# -gt 0 ]; do
  case $1 in
    --steps) steps=$2; shift 2 ;;
    --L) sizes=$2; shift 2 ;;
    --scene) scene=$2; shift 2 ;;
    --grantraj) grantraj=$2; shift 2 ;;
    *) echo "usage: $0 [--steps N] [--L \"20 40\"] [--scene FILE] [--grantraj BIN]" >&2; exit 2 ;;
  esac
done
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "%-6s %-9s %-6s %-10s %-12s %-10s\n" L N code peak_MB bytes/grain atom-steps/s
for L in $sizes; do
  sets=(--set box.L="$L" --set run.prep_strain=0 --set run.snapshot_every="$steps" --set run.checkpoint_every=0
    --set run.prod_strain="$(awk -v s="$steps" 'BEGIN {print s * 0.02 * 1e-3}')")
  "$grantraj" lammps-deck -q "$scene" "${sets[@]}" -o "$tmp/deck$L" --force
  sed -i '/^dump\|^dump_modify\|^fix observables/d' "$tmp/deck$L/in.lammps"  # stepping only
  n=$(awk '/ atoms$/ {print $1; exit}' "$tmp/deck$L/data.grantraj")
  for t in 1 2; do
    OMP_NUM_THREADS=$t /usr/bin/time -f "%M" -o "$tmp/rss" "$grantraj" generate "$scene" "${sets[@]}" --threads "$t" \
      --no-provenance -o "$tmp/g.h5" 2>"$tmp/gen.err"
    rate=$(grep -o '[0-9.e+]* atom-steps/s' "$tmp/gen.err" | cut -d' ' -f1)
    awk -v L="$L" -v n="$n" -v t="$t" -v m="$(cat "$tmp/rss")" -v r="$rate" \
      'BEGIN {printf "%-6s %-9s %-6s %-10.1f %-12.0f %-10s\n", L, n, "ours" t, m / 1024, m * 1024 / n, r}'
    rm -f "$tmp/g.h5"
    (cd "$tmp/deck$L" && /usr/bin/time -f "%M" -o rss mpirun -np "$t" --bind-to none lmp -in in.lammps -log log.txt \
      -screen none >/dev/null)
    awk -v L="$L" -v n="$n" -v t="$t" -v m="$(cat "$tmp/deck$L/rss")" -v s="$steps" \
      '/^Loop time of/ {r = n * s / $4} END {printf "%-6s %-9s %-6s %-10.1f %-12.0f %-10.3g\n", L, n, "lmp" t, m / 1024, m * 1024 / n, r}' \
      "$tmp/deck$L/log.txt"
  done
done
echo "(load $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) cores; $steps steps from the packing)"
