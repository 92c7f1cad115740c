#!/usr/bin/env bash
# The main job: sets up, builds, and runs the demo pipeline on the default scene,
# ending in a table and figures in out/ (or $1).
#
# The scene is datasets/scenes/demo.toml (552 polydisperse grains, phi 0.57, e_n 0.7,
# mu 0.5, k_t/k_n 2/7, dt 0.02, shear rate 0.005, strain 2 of preparation then 20
# recorded), run by the bundled generator, then
#   unshear | vpdf | msd-tensor | ktcompare | spectrum | integral-length | q6
# through pipes, `show` for the table, `grantraj plot` for the figures (out/msd.png,
# vpdf.png, spectrum.png, ... and their SVGs) and `grantraj report` for out/report.html.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/out}
bash "$root/cmake/install-deps.sh"
bash "$root/cmake/build.sh" "$root/build"
bash "$root/cmake/install-python.sh" "$root/build"
G=$root/build/tools/grantraj
mkdir -p "$out"
cd "$out"
echo "generating the demo scene (552 grains, strain 2 + 20 at shear rate 0.005)..." >&2
rm -f "$out/run.h5.part" "$out/run.h5.ckpt"
"$G" generate "$root/datasets/scenes/demo.toml" -o "$out/run.h5"
"$G" unshear -q "$out/run.h5" | "$G" vpdf -q | "$G" msd-tensor -q --blocks 5 | "$G" ktcompare -q |
  "$G" spectrum -q | "$G" integral-length -q | "$G" q6 -q -o "$out/demo.h5"
"$G" export "$out/demo.h5" msd -o "$out/msd.tsv" 2>/dev/null
"$G" export "$out/demo.h5" velocity/pdf -o "$out/vpdf.tsv"
"$G" export "$out/demo.h5" spectrum/E -o "$out/spectrum.tsv" 2>/dev/null || true
"$G" plot "$out/demo.h5" -o "$out"
"$G" report "$out/demo.h5" -o "$out/report.html" --title "grantraj demo"
echo "report: $out/report.html"
echo
"$G" show --brief "$out/demo.h5"
