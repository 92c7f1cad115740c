"""Shared by the Python tests (as tests/cli/harness.sh is by the shell ones): check()
counts what passed and lists what failed; finish() prints the closing line CTest's log
shows and exits 1 if anything failed."""
import sys

failures = []
passes = 0


def check(cond, what):
    global passes
    if cond:
        passes += 1
    else:
        failures.append(what)
        print("FAIL:", what, file=sys.stderr)


def finish():
    print(f"{passes} passed, {len(failures)} failed")
    sys.exit(1 if failures else 0)
