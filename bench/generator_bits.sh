#!/usr/bin/env bash
# Whether a change to the generator keeps its trajectories bit for bit: two `grantraj`
# builds run the paper's scene shortened (prep_strain 0.02, prod_strain 0.3) in four
# variants (polydisperse, monodisperse, mu = 0 with e_n = 1, Lees-Edwards) on 1 and on 2
# threads, and every dataset of each pair of outputs is compared by h5py (the files'
# bytes differ by the builds' revisions). GRANTRAJ_ISA applies to both; --isa sets it for
# NEW alone (OLD may predate the variable), so that each path of NEW can be checked
# against OLD's default (bench/README.md section 6).
#   bench/generator_bits.sh OLD_GRANTRAJ NEW_GRANTRAJ [--isa default|avx2|avx512]
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 OLD_GRANTRAJ NEW_GRANTRAJ [--isa ISA]" >&2; exit 2; }
old=$1 new=$2 isa=
shift 2
while [ $# -gt 0 ]; do
  case $1 in
    --isa) isa=$2; shift 2 ;;
    *) echo "$0: unknown option $1" >&2; exit 2 ;;
  esac
done
root=$(cd "$(dirname "$0")/.." && pwd)
python=${PYTHON:-/usr/bin/python3}  # Debian's, with h5py
work=$(mktemp -d "${TMPDIR:-/tmp}/grantraj-bits.XXXXXX")
trap 'rm -rf "$work"' EXIT
short=(--set run.prep_strain=0.02 --set run.prod_strain=0.3)
declare -A variant=(
  [poly]=""
  [mono]="--set particles.diameter.min=1 --set particles.diameter.max=1"
  [mu0_en1]="--set contact.mu=0 --set contact.en=1"
  [lees_edwards]="--set run.method=lees-edwards"
)
status=0
for name in poly mono mu0_en1 lees_edwards; do
  for t in 1 2; do
    # shellcheck disable=SC2086
    "$old" generate "$root/datasets/scenes/phi0.57_en0.7.toml" "${short[@]}" ${variant[$name]} --threads "$t" -q \
      --no-provenance -o "$work/old.h5"
    # shellcheck disable=SC2086
    env ${isa:+GRANTRAJ_ISA=$isa} "$new" generate "$root/datasets/scenes/phi0.57_en0.7.toml" "${short[@]}" \
      ${variant[$name]} --threads "$t" -q --no-provenance -o "$work/new.h5"
    if "$python" - "$work/old.h5" "$work/new.h5" "$name, $t thread(s)" <<'EOF'; then :; else status=1; fi
import sys, h5py, numpy as np
old, new, what = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r"), sys.argv[3]
def raw(d):  # the values' bits (strings as themselves)
    v = d[()]
    return v.tobytes() if isinstance(v, np.ndarray) and v.dtype != object else repr(v)
names = []
old.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
bad = [n for n in names if n not in new or raw(old[n]) != raw(new[n])]
print(f"{what}: {len(names)} datasets, {'identical' if not bad else 'DIFFERENT: ' + ' '.join(bad)}")
sys.exit(1 if bad else 0)
EOF
  done
done
exit $status
