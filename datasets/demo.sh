#!/usr/bin/env bash
# The main job: sets up, builds, and runs the demo pipeline on the default input (the
# shipped LAMMPS dump of a sheared dense box, datasets/lammps/sheared_box/), ending
# in a summary and a table. Outputs go to out/ (or $1).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/out}
bash "$root/cmake/install-deps.sh"
bash "$root/cmake/build.sh" "$root/build"
G=$root/build/tools/grantraj
mkdir -p "$out"
dump=$root/datasets/lammps/sheared_box/dump.sheared.gz
"$G" import-lammps "$dump" -o "$out/sheared_box.h5"
"$G" show "$out/sheared_box.h5"
"$G" export "$out/sheared_box.h5" lees_edwards/strain -o "$out/strain.tsv"
echo
echo "strain history (every 20th frame; full table in $out/strain.tsv):"
awk 'NR == 2 || (NR > 2 && (NR - 3) % 20 == 0)' "$out/strain.tsv" | column -t
