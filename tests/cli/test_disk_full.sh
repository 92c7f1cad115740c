#!/usr/bin/env bash
# Process-level tests of write failures: each writing tool (import-lammps, generate, unshear,
# vpdf), its output on a file system that refuses to grow it, exits 1 with one line
# "grantraj TOOL: cannot write ...: REASON: OUTPUT", prints no HDF5 diagnostics, never
# crashes and leaves no temporary file; generate keeps its .part, which --resume
# continues to the same bytes. REASON is "File too large" under `ulimit -f` (the tool
# ignores SIGXFSZ) and "No space left on device" on a small tmpfs (root only, else skipped).
# usage: test_disk_full.sh GRANTRAJ SOURCE_DIR
set -u
source "$(dirname "$0")/harness.sh"
DUMP=$SRC/datasets/lammps/sheared_box/dump.sheared.gz
SCENE=$SRC/tests/data/scene_generate.toml # 225 grains, 294 frames, a checkpoint every 2000 steps

# refused DESC OUT REASON -- CMD...: CMD, writing OUT, is refused with REASON as above.
# Leaves its message in $err.
refused() {
  local desc=$1 out=$2 reason=$3
  shift 4
  local rc
  mkdir -p "$(dirname "$out")"
  err=$("$@" 2>&1 >/dev/null)
  rc=$?
  if [[ $rc -ne 1 ]]; then bad "$desc: exit $rc, expected 1: $err"; return; fi
  if [[ $err == *HDF5-DIAG* || $(wc -l <<<"$err") -ne 1 ]]; then bad "$desc: not one line: $err"; return; fi
  if [[ $err != "grantraj "*": cannot write "*": $reason: $out" ]]; then bad "$desc: message: $err"; return; fi
  ok
  no_output "$out" "$desc"
}
# with_limit KIB CMD...: CMD with files limited to KIB KiB.
with_limit() (
  ulimit -f "$1"
  shift
  exec "$@"
)

# The input of unshear and vpdf, and the reference of --resume: an uninterrupted run.
"$G" generate "$SCENE" -o "$T/ref.h5" -q --no-provenance || bad "reference run"

# --- EFBIG under ulimit -f, each case in a directory of its own ---
E=$T/efbig
refused "import-lammps, ulimit" "$E/a/imp.h5" "File too large" -- \
  with_limit 1000 "$G" import-lammps "$DUMP" -o "$E/a/imp.h5" -q
refused "unshear, ulimit" "$E/b/u.h5" "File too large" -- \
  with_limit 1000 "$G" unshear "$T/ref.h5" -o "$E/b/u.h5" -q
refused "unshear --carry copy, ulimit" "$E/c/u.h5" "File too large" -- \
  with_limit 1000 "$G" unshear "$T/ref.h5" --carry copy -o "$E/c/u.h5" -q
refused "vpdf, ulimit" "$E/d/v.h5" "File too large" -- with_limit 16 "$G" vpdf "$T/ref.h5" -o "$E/d/v.h5" -q
# 5000 KiB: the second row of chunks (frame 194) is refused, after three checkpoints.
GEN=$E/e/g.h5
refused "generate, ulimit" "$GEN" "File too large" -- \
  with_limit 5000 "$G" generate "$SCENE" -o "$GEN" -q --no-provenance
if [[ $err == *"cannot write $GEN.part (it keeps the frames written so far; --resume continues"* &&
  -e $GEN.part && -e $GEN.ckpt ]]; then ok; else bad "generate keeps its .part: $err"; fi
if "$G" generate "$SCENE" -o "$GEN" -q --no-provenance --resume && cmp -s "$GEN" "$T/ref.h5" &&
  [[ ! -e $GEN.part ]]; then ok; else bad "generate --resume after the refusal: not the reference's bytes"; fi

# --- ENOSPC on a 1 MiB tmpfs, emptied after each case ---
F=$T/full
mkdir -p "$F"
if mount -t tmpfs -o size=1m tmpfs "$F" 2>/dev/null; then
  trap 'umount "$F"; rm -rf "$T"' EXIT
  full() { # DESC NAME -- CMD...
    local desc=$1 name=$2
    shift 3
    refused "$desc" "$F/$name" "No space left on device" -- "$@"
    rm -rf "${F:?}"/* "$F"/.??*
  }
  full "import-lammps, full" imp.h5 -- "$G" import-lammps "$DUMP" -o "$F/imp.h5" -q
  full "unshear, full" u.h5 -- "$G" unshear "$T/ref.h5" -o "$F/u.h5" -q
  full "unshear --carry copy, full" u.h5 -- "$G" unshear "$T/ref.h5" --carry copy -o "$F/u.h5" -q
  cat /dev/zero >"$F/filler" 2>/dev/null # vpdf writes 40 kB: no room at all
  full "vpdf, full" v.h5 -- "$G" vpdf "$T/ref.h5" -o "$F/v.h5" -q
  refused "generate, full" "$F/g.h5" "No space left on device" -- "$G" generate "$SCENE" -o "$F/g.h5" -q
  if [[ $err == *"cannot write $F/g.h5.part (it keeps the frames written so far"* ]] &&
    "$G" show "$F/g.h5.part" | grep -q 'trajectory: 225 particles'; then ok; else bad "generate keeps a readable .part: $err"; fi
else
  echo "skip: cannot mount a tmpfs (not root): no ENOSPC checks"
fi
finish
