#!/usr/bin/env bash
# `grantraj plot` and `grantraj report` on small chains, the page opened in headless
# Chromium (Debian's chromium): two generated runs (tests/data/scene_generate.toml at
# phi 0.50 and 0.55, strain 1.2) through unshear | vpdf | msd-tensor | ktcompare, and the
# shipped LAMMPS dump through import-lammps | unshear | vpdf | msd-tensor | spectrum |
# integral-length | q6. Checks: the figures each document's results call for (only the
# PDFs for a vpdf document; exit 1 with nothing to plot), the plotted numbers and units
# are the document's, the same bytes twice, bad command lines; then the report of the
# three runs renders (non-blank screenshot showing the figures), holds every figure as
# inline SVG and logs no console error (check_page.py).
# usage: test_report.sh GRANTRAJ SOURCE_DIR   (exit 77, a skip, where chromium is missing)
set -u
source "$(dirname "$0")/../cli/harness.sh"
PY=/usr/bin/python3
HERE=$SRC/tests/browser
TOOLS=$(dirname "$G")/plot-tools
S=$SRC/tests/data/scene_generate.toml
DUMP=$SRC/datasets/lammps/sheared_box/dump.sheared.gz
cd "$T"

# --- the command line ---
expect 0 'vpdf_tails' "help plot lists the figures" -- "$G" help plot
expect 0 'comparison table' "help report" -- "$G" report --help
expect 2 'grantraj plot: .*DOC' "plot without a document" -- "$G" plot
expect 2 'grantraj plot: --format gif' "plot --format gif" -- "$G" plot x.h5 --format gif
expect 2 'grantraj report: .*--bogus' "report --bogus" -- "$G" report --bogus x.h5
expect 1 'grantraj plot: no such file: missing.h5' "plot a missing file" -- "$G" plot missing.h5
echo "not HDF5" >text.h5
expect 1 'grantraj report: cannot open as HDF5 .*: text.h5' "report on a text file" -- "$G" report text.h5 -o r.html
no_output "$T/r.html" "report on a text file"

# --- the chains (about 6 s on a busy machine) ---
for phi in 0.50 0.55; do
  "$G" generate -q "$S" --set particles.phi=$phi --set run.prod_strain=1.2 -o g$phi.h5 || bad "generate phi $phi"
  "$G" unshear -q g$phi.h5 | "$G" vpdf -q | "$G" msd-tensor -q --blocks 2 --fit-strain 0.2,0.4 |
    "$G" ktcompare -q -o k$phi.h5 || bad "chain phi $phi"
done
"$G" import-lammps -q "$DUMP" -o run.h5 || bad "import-lammps"
"$G" unshear -q run.h5 -o u.h5 && "$G" vpdf -q u.h5 -o v.h5 || bad "unshear, vpdf"
"$G" msd-tensor -q --blocks 2 v.h5 | "$G" spectrum -q | "$G" integral-length -q | "$G" q6 -q --every 10 -o l.h5 ||
  bad "lammps chain"

# --- grantraj plot ---
expect 1 'grantraj plot: nothing to plot: .*: run.h5' "a bare trajectory has nothing to plot" -- "$G" plot run.h5 -o bare
if [[ ! -e bare ]] || [[ -z $(ls -A bare) ]]; then ok; else bad "nothing to plot wrote $(ls bare)"; fi
mkdir -p moved && cp v.h5 moved/
expect 1 'grantraj plot: the document refers to run.h5 for /[a-z0-9/]+, and that file is missing .*: moved/v.h5' \
  "a document whose source is gone" -- "$G" plot moved/v.h5 -o moved
figs() { (cd "$1" && ls | sort | tr '\n' ' '); }
"$G" plot -q v.h5 -o vonly && "$G" plot -q v.h5 -o vonly2 || bad "plot v.h5"
want="vpdf.png vpdf.svg vpdf_tails.png vpdf_tails.svg "
[[ $(figs vonly) == "$want" ]] && ok || bad "a vpdf document drew '$(figs vonly)', not '$want'"
"$G" plot l.h5 -o lam >lam.list || bad "plot l.h5"
want=""
for n in correlation diffusion msd q6 spectrum vpdf vpdf_tails; do want+="$n.png $n.svg "; done
[[ $(figs lam) == "$want" ]] && ok || bad "the LAMMPS chain drew '$(figs lam)', not '$want'"
for f in vonly/*; do cmp -s "$f" "vonly2/${f#vonly/}" && ok || bad "$f differs between two runs"; done
"$G" plot k0.55.h5 -o gen --format svg >gen.list || bad "plot k0.55.h5"
want=""
for n in contacts diffusion energy msd pressure regime vpdf vpdf_tails; do want+="$n.svg "; done
[[ $(figs gen) == "$want" ]] && ok || bad "the generated chain drew '$(figs gen)', not '$want'"
if PYTHONPATH=$TOOLS "$PY" "$HERE/check_figures.py" l.h5 k0.55.h5; then ok; else bad "check_figures.py"; fi

# --- grantraj report, in the browser ---
"$G" report k0.50.h5 k0.55.h5 l.h5 -o report.html || bad "report"
"$G" report v.h5 -o v1.html && "$G" report v.h5 -o v2.html && cmp -s v1.html v2.html || bad "report bytes differ"
CHROMIUM=$(command -v chromium || true)
if [[ -z $CHROMIUM ]]; then
  echo "chromium missing (cmake/install-deps.sh installs it): the browser checks skipped"
  finish && exit 77
  exit 1
fi
# The figures the page must hold, in its order: the comparison's (each quantity both
# generated runs have), then each run's as `plot` drew them (the two generated runs, one
# scene at two phi, draw the same figures).
names() { tr ' ' '\n' <"$1" | sed -n 's|^[a-z]*/\(.*\)\.svg$|\1|p'; }
{
  for q in D_xx D_yy D_zz D_xz xi T kurtosis_y Z p I; do echo "vs_phi_$q"; done
  names gen.list
  names gen.list
  names lam.list
} >expected
browse() { # browse PAGE SHOT DOM LOG: a screenshot (unless SHOT is -) and the DOM of file://PAGE
  local opts=(--headless --no-sandbox --disable-gpu --hide-scrollbars --enable-logging=stderr --v=0
    --user-data-dir="$T/profile" --window-size=1280,6000)
  : >"$4"
  [[ $2 == - ]] || timeout 60 "$CHROMIUM" "${opts[@]}" --screenshot="$2" "file://$1" 2>"$4" >/dev/null
  timeout 60 "$CHROMIUM" "${opts[@]}" --dump-dom "file://$1" 2>>"$4" >"$3"
}
browse "$T/report.html" shot.png dom.html chromium.log
if out=$("$PY" "$HERE/check_page.py" shot.png dom.html chromium.log expected 2>&1); then ok; else bad "the page in chromium: $out"; fi
# The checks can fail: a page with a console error and a figure missing is caught.
sed 's|</body>|<script>console.error("planted")</script></body>|; s|data-figure="vs_phi_D_xx"|data-figure="gone"|' \
  report.html >planted.html
browse "$T/planted.html" - dom2.html chromium2.log
out=$("$PY" "$HERE/check_page.py" shot.png dom2.html chromium2.log expected 2>&1)
grep -q 'planted' <<<"$out" && grep -q "'gone'" <<<"$out" && ok || bad "the planted faults went unseen: $out"
finish
