#!/usr/bin/env bash
# The pipe hand-off between grantraj tools (docs/file-format.md, "Pipes"): each side
# against an independent implementation of the protocol (handoff_peer.py), a chain by
# hand-off against the same chain streamed (GRANTRAJ_HANDOFF=0) and through files, a
# non-grantraj reader still getting the document's bytes, and nothing left in $TMPDIR
# after a failed writer or a signal.
# usage: test_handoff.sh GRANTRAJ SOURCE_DIR
set -u
source "$(dirname "$0")/harness.sh"
cd "$T" || exit 1
export TMPDIR=$T/tmp
mkdir -p "$TMPDIR"
PY=/usr/bin/python3
PEER=$SRC/tests/cli/handoff_peer.py
empty_tmp() { [[ -z $(ls -A "$TMPDIR") ]] && ok || bad "$1: left in TMPDIR: $(ls -A "$TMPDIR")"; }
sed -e 's/^prod_strain = .*/prod_strain = 1.0/' -e 's/^contacts = .*/contacts = false/' \
  -e 's/^stress = .*/stress = false/' "$SRC/datasets/scenes/demo.toml" >scene.toml
"$G" generate -q scene.toml -o run.h5 || { bad "generate"; finish; exit; }
"$G" unshear -q run.h5 -o u.h5 || bad "unshear to a file"
u_bytes=$(stat -c %s u.h5)

# The writer hands over: the peer's spool holds the whole document, the pipe a record.
# (The hand-off is best effort: a writer that finishes before its reader has started
# streams. The peer needs a moment to start.)
late() { sleep 1; "$@"; }
out=$(late "$G" unshear -q run.h5 | $PY "$PEER" read)
[[ $out == "handoff "* && $out == *"particles"* ]] && ok || bad "grantraj writer to a grantraj-style reader: $out"
out=$(GRANTRAJ_HANDOFF=0 late "$G" unshear -q run.h5 | $PY "$PEER" read)
[[ $out == "stream "* ]] && ok || bad "GRANTRAJ_HANDOFF=0 still hands over: $out"
# The reader takes over: grantraj reads a document of which the pipe carried only the record.
out=$($PY "$PEER" write u.h5 | "$G" show -)
grep -q "^stdin ($u_bytes bytes)" <<<"$out" && ok || bad "grantraj reader of a hand-off: $out"
empty_tmp "after the peers"

# A chain by hand-off gives what the streamed chain and the file chain give.
msd=(msd-tensor -q --blocks 4 --fit-strain 0.05,0.15)
"$G" unshear -q run.h5 | "$G" vpdf -q | "$G" "${msd[@]}" -o handed.h5 || bad "the hand-off chain"
export GRANTRAJ_HANDOFF=0
"$G" unshear -q run.h5 | "$G" vpdf -q | "$G" "${msd[@]}" -o streamed.h5 || bad "the streamed chain"
unset GRANTRAJ_HANDOFF
"$G" vpdf -q u.h5 -o v.h5 && "$G" "${msd[0]}" v.h5 "${msd[@]:1}" -o file.h5 || bad "the file chain"
for f in streamed file; do
  $PY "$SRC/tests/cli/compare_observables.py" handed.h5 $f.h5 >cmp.txt 2>&1 && ok || { cat cmp.txt; bad "hand-off and $f chains differ"; }
done
[[ $(stat -c %a handed.h5) == $(stat -c %a file.h5) ]] && ok || bad "a handed-over output has mode $(stat -c %a handed.h5)"
# Readers that are not grantraj get the bytes.
"$G" unshear -q run.h5 | cat >cat.h5
"$G" unshear -q run.h5 | tee tee.h5 | "$G" show - >/dev/null
for f in cat tee; do
  "$G" show $f.h5 >/dev/null 2>&1 && ok || bad "unshear | $f: not a document"
done
empty_tmp "after the chains"

# A writer that fails sends nothing: the reader says so and leaves nothing.
expect 1 "empty input.*stdin" "empty pipe" -- "$G" vpdf -q < <(true)
(exit 1) | "$G" vpdf -q >/dev/null 2>err.txt; grep -q "empty input" err.txt && ok || bad "failed writer: $(cat err.txt)"
# A reader stopped by a signal while it waits removes its spool and its marker.
mkfifo fifo
"$G" vpdf -q -o sig.h5 <fifo &
reader=$!
exec 3>fifo
for _ in $(seq 50); do [[ -n $(ls -A "$TMPDIR") ]] && break; sleep 0.1; done
[[ -n $(ls -A "$TMPDIR") ]] && ok || bad "the waiting reader announced nothing"
kill -TERM $reader
wait $reader
exec 3>&-
empty_tmp "after SIGTERM"
compgen -G ".sig.h5.*" >/dev/null && bad "SIGTERM left $(ls -A . | grep sig)" || ok
finish
