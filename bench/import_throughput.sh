#!/bin/sh
# One command for the import benchmark: see import_throughput.py --help and README.md.
# Example: bench/import_throughput.sh --frames 1001 --atoms 1078
exec /usr/bin/python3 "$(dirname "$0")/import_throughput.py" "$@"
