#!/usr/bin/env bash
# Builds (if needed) and runs the LAMMPS-dump fuzzer for a fixed time on a throw-away
# copy of tests/fuzz/corpus. Exits non-zero on any crash, sanitizer report, timeout,
# leak or out-of-memory. See tests/fuzz/README.md.
#
#   tests/fuzz/run_fuzz.sh SECONDS [extra libFuzzer flags...]
#   tests/fuzz/run_fuzz.sh --replay [FILES...]   # default: tests/fuzz/regressions/*
#       runs each file once; non-zero if any still crashes (to check fixes)
#
# Environment:
#   FUZZ_BUILD_DIR  build directory (default: <repo>/build-fuzz; configured if missing)
#   FUZZ_WORKERS    parallel fuzzing processes (default 1; >1 uses libFuzzer -fork=N)
#   FUZZ_KEEP=1     keep the work directory (grown corpus, log) even when nothing failed
set -euo pipefail

# Everything is inside main so bash parses the whole script before running it: editing
# this file while a run is in progress cannot break that run.
main() {
  usage() { echo "usage: $0 SECONDS [libFuzzer flags...] | $0 --replay [FILES...]" >&2; exit 2; }
  [[ $# -ge 1 ]] || usage
  replay=0
  if [[ $1 == --replay ]]; then
    replay=1
    shift
  else
    [[ $1 =~ ^[0-9]+$ && $1 -gt 0 ]] || usage
    seconds=$1
    shift
  fi

  here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
  repo=$(cd "$here/../.." && pwd)
  build=${FUZZ_BUILD_DIR:-$repo/build-fuzz}
  workers=${FUZZ_WORKERS:-1}
  fuzzer=$build/tests/fuzz/fuzz_lammps_dump

  # --- build -------------------------------------------------------------------------
  if [[ ! -f $build/CMakeCache.txt ]]; then
    CC=${CC:-clang} CXX=${CXX:-clang++} cmake -S "$repo" -B "$build" -G Ninja \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANTRAJ_FUZZ=ON -DGRANTRAJ_SANITIZE=ON \
      -DGRANTRAJ_BUILD_TESTS=OFF -DGRANTRAJ_BUILD_BENCH=OFF
  fi
  cmake --build "$build" --target fuzz_lammps_dump

  export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:symbolize=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:symbolize=1}

  # --- replay ------------------------------------------------------------------------
  if [[ $replay == 1 ]]; then
    shopt -s nullglob
    files=("$@")
    [[ ${#files[@]} -gt 0 ]] || files=("$here"/regressions/*)
    failed=0
    for f in "${files[@]}"; do
      if out=$("$fuzzer" -rss_limit_mb=2048 -timeout=10 "$f" 2>&1); then
        echo "PASS $f"
      else
        echo "FAIL $f"
        grep -E "runtime error|ERROR: |SUMMARY" <<<"$out" | head -3 | sed 's/^/     /'
        failed=$((failed + 1))
      fi
    done
    echo "run_fuzz.sh: $failed of ${#files[@]} inputs crash"
    if [[ $failed -eq 0 ]]; then exit 0; else exit 1; fi
  fi

  # --- run ---------------------------------------------------------------------------
  work=$(mktemp -d "${TMPDIR:-/tmp}/grantraj-fuzz.XXXXXX")
  mkdir -p "$work/corpus" "$work/artifacts"
  cp "$here"/corpus/* "$work/corpus/"   # the repo corpus is only read, never grown
  log=$work/fuzz.log

  flags=(
    -max_total_time="$seconds"
    -timeout=10
    -rss_limit_mb=2048
    -max_len=65536
    -dict="$here/lammps.dict"
    -artifact_prefix="$work/artifacts/"
    -print_final_stats=1
  )
  if [[ $workers -gt 1 ]]; then flags+=(-fork="$workers"); fi

  echo "run_fuzz.sh: $fuzzer ${flags[*]} $work/corpus $* (log: $log)"
  set +e
  (cd "$work" && "$fuzzer" "${flags[@]}" "$work/corpus" "$@") 2>&1 | tee "$log"
  rc=${PIPESTATUS[0]}
  set -e

  shopt -s nullglob
  artifacts=("$work"/artifacts/*)
  if [[ $rc -ne 0 || ${#artifacts[@]} -gt 0 ]]; then
    echo "run_fuzz.sh: FAILED (libFuzzer exit $rc); reproducers:" >&2
    for a in "${artifacts[@]}"; do echo "  $a" >&2; done
    echo "run_fuzz.sh: replay one with: $fuzzer <file>   (FUZZ_VERBOSE=1 shows rejections)" >&2
    echo "run_fuzz.sh: work directory kept: $work" >&2
    exit $((rc != 0 ? rc : 1))
  fi
  echo "run_fuzz.sh: OK, no crash in ${seconds}s; corpus grew to $(ls "$work/corpus" | wc -l) inputs"
  if [[ ${FUZZ_KEEP:-0} == 1 ]]; then
    echo "run_fuzz.sh: work directory kept: $work"
  else
    rm -rf "$work"
  fi
}

main "$@"
exit
