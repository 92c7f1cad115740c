#!/usr/bin/env bash
# Sets up (Debian packages), builds and runs the whole test suite.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/cmake/install-deps.sh"
bash "$root/cmake/build.sh" "$root/build"
bash "$root/cmake/install-python.sh" "$root/build"
cd "$root/build"
ctest --output-on-failure --parallel "$(nproc)" "$@"
