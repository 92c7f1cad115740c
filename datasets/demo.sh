#!/usr/bin/env bash
# The main job: sets up, builds, and runs the demo pipeline on the default scene,
# ending in a table and figures in out/ (or $1).
#
# Until the bundled generator exists (issue 3) the scene is run by LAMMPS:
# datasets/lammps/sheared_box/in.lammps (362 polydisperse grains, phi 0.55, e_n 0.7,
# mu 0.5, k_t/k_n 2/7, dt 0.02) at shear rate 0.01 for strain 20 (about 6 s), then
#   import-lammps | unshear | vpdf | msd-tensor | ktcompare
# through pipes, `show` for the table, and datasets/plot_demo.py for the figures.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/out}
bash "$root/cmake/install-deps.sh"
bash "$root/cmake/build.sh" "$root/build"
G=$root/build/tools/grantraj
mkdir -p "$out"
cd "$out"
echo "running LAMMPS on the demo scene (strain 20 at shear rate 0.01)..." >&2
lmp -in "$root/datasets/lammps/sheared_box/in.lammps" -var srate 0.01 -var nprep 10000 -var nprod 100000 \
  -var ndump 250 -var fmt %.12g -var dumpfile "$out/dump.demo.txt" -log "$out/log.lammps" -screen none
"$G" import-lammps -q "$out/dump.demo.txt" | "$G" unshear -q | "$G" vpdf -q | "$G" msd-tensor -q --blocks 5 |
  "$G" ktcompare -q --restitution 0.7 -o "$out/demo.h5"
"$G" export "$out/demo.h5" msd -o "$out/msd.tsv" 2>/dev/null
"$G" export "$out/demo.h5" velocity/pdf -o "$out/vpdf.tsv"
/usr/bin/python3 "$root/datasets/plot_demo.py" "$out/demo.h5" "$out"
echo
"$G" show --brief "$out/demo.h5"
