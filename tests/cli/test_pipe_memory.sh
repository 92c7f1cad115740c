#!/usr/bin/env bash
# Piped documents go through a spool on disk, not memory: a chain whose documents are
# larger than msd-tensor's --memory keeps every stage's peak RSS far below them, and
# gives the observables of the same chain through files. Also the spool leaves nothing
# in $TMPDIR, and a document piped from a file refers to it instead of copying it.
# usage: test_pipe_memory.sh GRANTRAJ SOURCE_DIR
set -u
source "$(dirname "$0")/harness.sh"
cd "$T" || exit 1
export TMPDIR=$T/tmp
mkdir -p "$TMPDIR"
# 552 grains, 4001 frames (one every 10 steps) with velocities: a 130 MB trajectory;
# unshear adds u and dv, 106 MB more, which flow through the pipes.
sed -e 's/^prep_strain = .*/prep_strain = 0.2/' -e 's/^prod_strain = .*/prod_strain = 4.0/' \
  -e 's/^snapshot_every = .*/snapshot_every = 10/' -e 's/^contacts = .*/contacts = false/' \
  -e 's/^stress = .*/stress = false/' "$SRC/datasets/scenes/demo.toml" >scene.toml
"$G" generate -q scene.toml -o run.h5 || { bad "generate"; finish; exit; }
rss() { awk '/Maximum resident set size/ {print int($NF / 1024)}' "$1"; }
/usr/bin/time -v "$G" unshear -q run.h5 2>u.time | /usr/bin/time -v "$G" vpdf -q 2>v.time |
  /usr/bin/time -v "$G" msd-tensor -q --blocks 5 --fit-strain 0.2,0.6 --memory 16M -o pipe.h5 2>m.time
[[ -s pipe.h5 ]] && ok || bad "the pipe chain wrote nothing"
doc=$(( $(stat -c %s run.h5) / 1048576 ))
for s in u v m; do
  r=$(rss $s.time)
  # A stage's own buffers: one frame (13 KB a field), msd-tensor's 16 MB block, the
  # libraries (~20 MB); the documents are 130-240 MB.
  echo "stage $s: peak RSS ${r:-?} MB (trajectory ${doc} MB)"
  if [[ -n $r && $r -lt 80 ]]; then ok; else bad "stage $s: peak RSS ${r:-?} MB with a ${doc} MB document"; fi
done
[[ -z $(ls -A "$TMPDIR") ]] && ok || bad "spool files left in TMPDIR: $(ls "$TMPDIR")"
"$G" unshear -q run.h5 -o u.h5 && "$G" vpdf -q u.h5 -o v.h5 && "$G" msd-tensor -q --blocks 5 --fit-strain 0.2,0.6 --memory 16M v.h5 -o file.h5 ||
  bad "the file chain"
/usr/bin/python3 "$SRC/tests/cli/compare_observables.py" pipe.h5 file.h5 >compare.txt 2>&1 && ok || { cat compare.txt; false; } ||
  bad "pipe and file chains differ in /observables"
# What unshear sends down a pipe from a file: its own u and dv plus links, not the input.
"$G" unshear -q run.h5 | cat >piped-u.h5
u_bytes=$(stat -c %s u.h5); p_bytes=$(stat -c %s piped-u.h5); r_bytes=$(stat -c %s run.h5)
(( p_bytes < u_bytes + 100000 && u_bytes < r_bytes )) && ok ||
  bad "piped unshear output is $p_bytes B (file output $u_bytes B, input $r_bytes B)"
finish
