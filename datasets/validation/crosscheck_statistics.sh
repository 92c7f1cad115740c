#!/usr/bin/env bash
# Statistical cross-check of the generator with LAMMPS (issue 3; a validation run, not a
# CI test): the paper's phi = 0.57, e_n = 0.7 scene at L = 10, run by `grantraj generate`
# and by its `lammps-deck` in LAMMPS (2 MPI ranks), each for strain 20 after strain 2 of
# preparation. Compares velocity variances and excess kurtosis (grantraj vpdf), the
# virial pressure tensor and the coordination number, each with block error bars.
#   datasets/validation/crosscheck_statistics.sh [--strain 20] [--workdir DIR] [--grantraj BIN]
# Prints a table and exits 1 if any quantity differs by more than 3 combined sigma.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
strain=20 work=${TMPDIR:-/tmp}/grantraj-validation grantraj=$root/build/tools/grantraj
while [ $# -gt 0 ]; do
  case $1 in
    --strain) strain=$2; shift 2 ;;
    --workdir) work=$2; shift 2 ;;
    --grantraj) grantraj=$2; shift 2 ;;
    *) echo "usage: $0 [--strain S] [--workdir DIR] [--grantraj BIN]" >&2; exit 2 ;;
  esac
done
mkdir -p "$work"
scene=$work/phi0.57_en0.7_L10.toml
sed -e 's/^L = 20.0 .*/L = 10.0/' -e "s/^prod_strain = .*/prod_strain = $strain/" -e 's/^prep_strain = .*/prep_strain = 2.0/' \
  -e 's/^name = .*/name = "phi0.57_en0.7_L10"/' "$root/datasets/scenes/phi0.57_en0.7.toml" >"$scene"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
start=$(date +%s)
"$grantraj" generate -q "$scene" -o "$work/grantraj.h5"
echo "grantraj generate: $(( $(date +%s) - start )) s" >&2
rm -rf "$work/deck"
"$grantraj" lammps-deck -q "$scene" -o "$work/deck" >/dev/null
start=$(date +%s)
(cd "$work/deck" && mpirun -np 2 --oversubscribe lmp -in in.lammps -log log.lammps -screen none >/dev/null)
echo "lammps (2 ranks): $(( $(date +%s) - start )) s" >&2
"$grantraj" import-lammps -q "$work/deck/dump.lammps" -o "$work/lammps.h5"
for code in grantraj lammps; do
  "$grantraj" unshear -q "$work/$code.h5" | "$grantraj" vpdf -q -o "$work/$code.vpdf.h5"
done
/usr/bin/python3 "$root/datasets/validation/compare_statistics.py" "$work"
