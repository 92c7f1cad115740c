#!/usr/bin/env bash
# By hand, not in ctest (about 0.5 s a kill): N runs of the test scene killed with -9 at
# a random moment after their first checkpoint, each resumed and compared byte for byte
# with an uninterrupted run. Prints each failure and the count; exit 1 if any.
# usage: tests/cli/kill9_stress.sh GRANTRAJ [N=100] [SCENE=tests/data/scene_generate.toml]
set -u
G=$(realpath "$1")
N=${2:-100}
S=$(realpath "${3:-$(dirname "$0")/../data/scene_generate.toml}")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
mkdir -p "$T/ref"
(cd "$T/ref" && "$G" generate -q "$S" -o run.h5) || { echo "the uninterrupted run failed"; exit 1; }
fail=0 killed=0
for i in $(seq 1 "$N"); do
  d=$T/k$i
  mkdir -p "$d"
  (cd "$d" && exec "$G" generate -q "$S" -o run.h5 2>err) &
  pid=$!
  for _ in $(seq 1 5000); do
    [[ -e $d/run.h5.ckpt ]] && break
    sleep 0.002
  done
  sleep "0.$(printf %03d $((RANDOM % 250)))"
  kill -9 $pid 2>/dev/null
  wait $pid 2>/dev/null
  [[ -e $d/run.h5 ]] && { rm -rf "$d"; continue; }  # it had finished
  killed=$((killed + 1))
  if ! (cd "$d" && "$G" generate -q "$S" -o run.h5 --resume 2>err); then
    echo "kill $i: resume failed: $(cat "$d/err")"
    fail=$((fail + 1))
  elif ! cmp -s "$d/run.h5" "$T/ref/run.h5"; then
    echo "kill $i: the resumed run differs from the uninterrupted one"
    fail=$((fail + 1))
  fi
  rm -rf "$d"
done
echo "kill9_stress: $fail failures in $killed killed runs"
[[ $fail -eq 0 ]]
