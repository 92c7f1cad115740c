#!/usr/bin/env bash
# usage: run.sh BUILD_DIR SOURCE_DIR: installs BUILD_DIR into a temporary prefix and
# builds and runs the consumer against it.
set -euo pipefail
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$1" --prefix "$tmp/prefix" >/dev/null
cmake -S "$2/tests/consumer" -B "$tmp/build" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/build" >/dev/null
"$tmp/build/consumer"
test -x "$tmp/prefix/bin/grantraj"
echo "1 passed, 0 failed"
