#!/usr/bin/env bash
# Configures and builds grantraj into BUILD_DIR (default build/), passing extra cmake args.
# usage: cmake/build.sh [BUILD_DIR] [cmake args...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-$root/build}
shift || true
# Benchmarks are built by their own commands (bench/README.md), not here.
cmake -S "$root" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DGRANTRAJ_BUILD_BENCH=OFF "$@" >/dev/null
cmake --build "$dir" --parallel "$(nproc)"
