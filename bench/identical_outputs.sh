#!/usr/bin/env bash
# Two grantraj binaries on the same inputs: every HDF5 file they write must hold the same
# content (each dataset's dtype, shape, chunks, filters and bytes, each attribute, each
# link), and every text output the same text. One line per case; exit 1 on any difference.
#   bench/identical_outputs.sh OLD_GRANTRAJ NEW_GRANTRAJ [WORKDIR]
#   CASES="b c" bench/identical_outputs.sh ...   # only some of the cases below (default "a b c d")
#   NEW_ISA=avx2 bench/identical_outputs.sh ...   # NEW's force loop forced (GRANTRAJ_ISA, NEW only:
#                                                 # OLD may predate it), so each path meets OLD's
# Cases (about 2-3 minutes on the shared 2-core VM):
#  (a) `generate` of the four scenes the generator tests run (tests/data/scene_generate.toml,
#      tests/data/scene_small.toml, and test_generate.sh's lees-edwards and 4260-grain
#      variants of the first) at --threads 1 and 2: the finished document and the report;
#      then a run stopped by SIGINT at its first chance (step 64: strace injects the signal
#      as the .part is created), its .part, .ckpt and message, and what its --resume finishes;
#      the 4260-grain scene through a flip (prod_strain 0.6) at --threads 2, both methods;
#      and `lammps-deck` of the first scene (in.lammps, data.grantraj);
#  (b) datasets/demo.sh's pipeline on datasets/scenes/demo.toml, at its full length (552
#      grains, 220000 steps, 800 frames; ~10 s a run): generate, then
#      unshear | vpdf | msd-tensor | ktcompare | spectrum | integral-length | q6, and its exports;
#  (c) the import benchmark's dump (bench/make_lammps_dump.py: 1001 frames x 1078 grains)
#      -> import-lammps -> unshear | msd-tensor;
#  (d) the paper's scene (datasets/scenes/phi0.57_en0.7.toml, 8623 grains) shortened to
#      strain 0.02 + 0.3, in the variants that compile different force loops (polydisperse,
#      monodisperse, mu = 0 with e_n = 1, Lees-Edwards), at --threads 1 and 2.
# Every tool runs with --no-provenance (the provenance records the git revision); the
# checkpoint's root attribute grantraj_version (also the revision) is not compared, nor
# /parameters/provenance if any. Needs h5py for /usr/bin/python3, and strace. Byte equality of each HDF5 file is reported too
# ("bytes same"), but only content decides: a derived document written through pipes
# (demo.h5, msd.h5) depends in bytes on its directory (its links are absolute while it is
# piped and made relative when it lands; the link heap keeps the longer names' room), and
# the two binaries run in different directories. Run twice in one place it is the same
# bytes.
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 OLD_GRANTRAJ NEW_GRANTRAJ [WORKDIR]" >&2; exit 2; }
OLD=$(realpath "$1") NEW=$(realpath "$2")
W=$(realpath -m "${3:-${TMPDIR:-/tmp}/grantraj-identical}")
SRC=$(cd "$(dirname "$0")/.." && pwd)
PY=/usr/bin/python3
rm -rf "$W"
mkdir -p "$W/in" "$W/old" "$W/new"
failed=0
want() { [[ " ${CASES:-a b c d} " == *" $1 "* ]]; }

cat >"$W/h5walk.py" <<'EOF'
"""h5walk.py A B: compares two HDF5 files object by object; prints the differences."""
import hashlib, sys
import h5py, numpy as np

IGNORED_PATHS = ("/parameters/provenance",)
IGNORED_ATTRS = {("/", "grantraj_version")}  # a checkpoint's: the git revision

def value_key(v):
    if isinstance(v, np.ndarray) and v.dtype.kind != "O":
        return (str(v.dtype), v.shape, hashlib.sha256(np.ascontiguousarray(v).tobytes()).hexdigest())
    return (type(v).__name__, repr(v.tolist() if isinstance(v, np.ndarray) else v))

def walk(path):
    out = {}
    def attrs(obj, name):
        for k in sorted(obj.attrs.keys()):
            if (name, k) in IGNORED_ATTRS:
                continue
            aid = obj.attrs.get_id(k)
            out[name + "@" + k] = (str(aid.dtype), aid.shape, value_key(obj.attrs[k]))
    def group(g, name):
        attrs(g, name or "/")
        for k in sorted(g.keys()):
            p = name + "/" + k
            if p.startswith(IGNORED_PATHS):
                continue
            link = g.get(k, getlink=True)
            if isinstance(link, h5py.ExternalLink):
                out[p] = ("external link", link.filename, link.path)
            elif isinstance(link, h5py.SoftLink):
                out[p] = ("soft link", link.path)
            else:
                obj = g[k]
                if isinstance(obj, h5py.Group):
                    group(obj, p)
                else:
                    out[p] = ("dataset", str(obj.dtype), obj.shape, obj.chunks, obj.compression,
                              obj.compression_opts, obj.shuffle, value_key(obj[()]))
                    attrs(obj, p)
    with h5py.File(path, "r") as f:
        group(f, "")
    return out

a, b = walk(sys.argv[1]), walk(sys.argv[2])
diff = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
for k in diff[:10]:
    print("  %s: %s | %s" % (k, a.get(k, "(absent)"), b.get(k, "(absent)")))
sys.exit(1 if diff else 0)
EOF

# report LABEL FILE...: compares each FILE of old/ and new/ (relative to the case dir).
report() {
  local label=$1 f bad="" notes=()
  shift
  for f in "$@"; do
    local o=$W/old/$label/$f n=$W/new/$label/$f
    if [[ ! -e $o || ! -e $n ]]; then
      bad+=" $f(missing)"
      continue
    fi
    case $f in
      *.h5 | *.part | *.ckpt)
        if ! $PY "$W/h5walk.py" "$o" "$n" >"$W/diff.txt"; then
          bad+=" $f"
          sed 's/^/    /' "$W/diff.txt"
        elif cmp -s "$o" "$n"; then notes+=("$f bytes same")
        else notes+=("$f content same, bytes differ"); fi ;;
      *) if cmp -s "$o" "$n"; then notes+=("$f same"); else bad+=" $f"; diff "$o" "$n" | head -5 | sed 's/^/    /' || true; fi ;;
    esac
  done
  if [[ -n $bad ]]; then
    echo "DIFFER    $label:$bad"
    failed=1
  else
    local IFS=';'
    echo "identical $label: ${notes[*]}" | sed 's/;/; /g'
  fi
}

# in_both LABEL CMD...: runs CMD (a shell snippet, $G the binary) in old/LABEL and new/LABEL.
in_both() {
  local label=$1 side
  shift
  for side in old new; do
    mkdir -p "$W/$side/$label"
    local bin=$OLD isa=${GRANTRAJ_ISA:-}
    [[ $side == new ]] && bin=$NEW isa=${NEW_ISA:-$isa}
    (cd "$W/$side/$label" && G=$bin PY=$PY W=$W GRANTRAJ_ISA=$isa bash -euo pipefail -c "$*") ||
      { echo "FAILED    $label ($side): $*" >&2; failed=1; }
  done
}

# SIGINT as the .part is created (after the handler is in, before the first step):
# the run stops at its first chance, step 64, on any machine.
stop_at_part="strace -f -o /dev/null -P run.h5.part -e trace=openat -e inject=openat:signal=SIGINT:when=1"
# Timings out of generate's report.
untimed='s/, [0-9.e+-]* s (stepping [0-9.e+-]* s), [0-9.e+-]* atom-steps\/s//'

# --- (a) the generator's test scenes ---
S=$SRC/tests/data/scene_generate.toml
cp "$S" "$W/in/generate.toml"
cp "$SRC/tests/data/scene_small.toml" "$W/in/small.toml"
sed 's|^method = "deform"|method = "lees-edwards"|' "$S" >"$W/in/lees_edwards.toml"
sed -e 's/^L = .*/L = 16.0/' -e 's/^prep_strain = .*/prep_strain = 0.02/' -e 's/^prod_strain = .*/prod_strain = 0.06/' \
  -e 's/^force = .*/force = true/' "$S" >"$W/in/big.toml"
want a && in_both deck "\$G lammps-deck $W/in/generate.toml -o deck -q"
want a && report deck deck/in.lammps deck/data.grantraj
want a && for scene in generate small lees_edwards big; do
  for t in 1 2; do
    gen="\$G generate $W/in/$scene.toml --threads $t --no-provenance -o run.h5"
    in_both "$scene-t$t" "$gen 2>report.raw; sed '$untimed' report.raw >report.txt"
    report "$scene-t$t" run.h5 report.txt
    in_both "$scene-t$t-stop" "{ $stop_at_part $gen 2>stop.raw && exit 1 || [ \$? -eq 130 ]; } &&
      sed '$untimed' stop.raw >stop.txt && cp run.h5.part part.h5.part && cp run.h5.ckpt ckpt.h5.ckpt &&
      $gen -q --resume"
    report "$scene-t$t-stop" part.h5.part ckpt.h5.ckpt stop.txt run.h5
  done
done

# Through a flip on two threads (the engine's shared region ends at one), both methods.
sed -e 's/^prod_strain = .*/prod_strain = 0.6/' -e 's/^snapshot_every = .*/snapshot_every = 200/' "$W/in/big.toml" \
  >"$W/in/big_flip.toml"
sed 's|^method = "deform"|method = "lees-edwards"|' "$W/in/big_flip.toml" >"$W/in/big_flip_lees_edwards.toml"
want a && for scene in big_flip big_flip_lees_edwards; do
  in_both "$scene-t2" "\$G generate $W/in/$scene.toml --threads 2 --no-provenance -o run.h5 2>report.raw
    sed '$untimed' report.raw >report.txt"
  report "$scene-t2" run.h5 report.txt
done

# --- (b) the demo pipeline (datasets/demo.sh) ---
q="-q --no-provenance"
want b && in_both demo "\$G generate $SRC/datasets/scenes/demo.toml --no-provenance -o run.h5 2>/dev/null
  \$G unshear $q run.h5 | \$G vpdf $q | \$G msd-tensor $q --blocks 5 | \$G ktcompare $q |
    \$G spectrum $q | \$G integral-length $q | \$G q6 $q -o demo.h5
  \$G export demo.h5 msd -o msd.tsv 2>/dev/null
  \$G export demo.h5 velocity/pdf -o vpdf.tsv
  \$G export demo.h5 spectrum/E -o spectrum.tsv 2>/dev/null || true"
want b && report demo run.h5 demo.h5 msd.tsv vpdf.tsv

# --- (c) the import benchmark's size ---
want c && $PY "$SRC/bench/make_lammps_dump.py" "$W/in/dump.txt" >/dev/null
want c && in_both import "\$G import-lammps $W/in/dump.txt --dt 0.02 $q -o imported.h5
  \$G unshear $q imported.h5 | \$G msd-tensor $q -o msd.h5"
want c && report import imported.h5 msd.h5

# --- (d) the paper's scene shortened, one variant per compiled force loop ---
paper="\$G generate $SRC/datasets/scenes/phi0.57_en0.7.toml --set run.prep_strain=0.02 --set run.prod_strain=0.3"
declare -A variant=([poly]="" [mono]="--set particles.diameter.min=1 --set particles.diameter.max=1"
  [mu0_en1]="--set contact.mu=0 --set contact.en=1" [lees_edwards]="--set run.method=lees-edwards")
want d && for name in poly mono mu0_en1 lees_edwards; do
  for t in 1 2; do
    in_both "paper_$name-t$t" "$paper ${variant[$name]} --threads $t -q --no-provenance -o run.h5"
    report "paper_$name-t$t" run.h5
  done
done

if [[ $failed -ne 0 ]]; then
  echo "outputs differ ($OLD vs $NEW)"
  exit 1
fi
echo "all outputs identical ($OLD vs $NEW)"
