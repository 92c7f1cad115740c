#!/usr/bin/env bash
# Two builds of bench_generator_speed side by side (A/B of a change), best of R rounds,
# A and B alternating per configuration: 1 thread on CPU 0, 1 thread on CPU 1, 2 threads
# on CPUs 0 and 1 (bench/README.md section 6: this VM's CPUs differ at times).
#   bench/generator_ab.sh OLD_BINARY NEW_BINARY [--steps 5000] [--rounds 3] [--prep 100000]
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 OLD_BINARY NEW_BINARY [--steps N] [--rounds R] [--prep STEPS]" >&2; exit 2; }
old=$1 new=$2
shift 2
steps=5000 rounds=3 prep=100000
while [ $# -gt 0 ]; do
  case $1 in
    --steps) steps=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --prep) prep=$2; shift 2 ;;
    *) echo "$0: unknown option $1" >&2; exit 2 ;;
  esac
done
cd "$(dirname "$0")/.."
run() {  # binary threads cpus -> atom-steps/s
  OMP_NUM_THREADS=$2 taskset -c "$3" "$1" --prep "$prep" --steps "$steps" --threads "$2" |
    awk '{for (i = 1; i <= NF; ++i) if ($(i) == "atom-steps/s") print $(i-1)}'
}
declare -A best
for _ in $(seq "$rounds"); do
  for cfg in "1 0" "1 1" "2 0,1"; do
    for b in "$old" "$new"; do
      read -r t c <<<"$cfg"
      v=$(run "$b" "$t" "$c")
      best["$b $cfg"]=$(awk -v a="${best["$b $cfg"]:-0}" -v b="$v" 'BEGIN {print (b > a) ? b : a}')
    done
  done
done
printf "%-8s %-12s %-12s %-12s\n" build "1t@cpu0" "1t@cpu1" "2t@cpu0,1"
for b in "$old" "$new"; do
  tag=$([ "$b" = "$old" ] && echo old || echo new)
  printf "%-8s %-12s %-12s %-12s\n" "$tag" "${best["$b 1 0"]}" "${best["$b 1 1"]}" "${best["$b 2 0,1"]}"
done
echo "atom-steps/s, best of $rounds rounds of $steps steps ($old vs $new)"
