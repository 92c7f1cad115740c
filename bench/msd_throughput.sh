#!/bin/sh
# One command for the MSD benchmark: see msd_throughput.py --help and README.md.
# Example: bench/msd_throughput.sh --frames 5000 --atoms 1078 --small-frames 1000
exec /usr/bin/python3 "$(dirname "$0")/msd_throughput.py" "$@"
