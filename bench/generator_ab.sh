#!/usr/bin/env bash
# Two builds of bench_generator_speed side by side (A/B of a change), A and B alternating
# per configuration: 1 thread on CPU 0, 1 thread on CPU 1, 2 threads on CPUs 0 and 1
# (bench/README.md section 6: this VM's CPUs differ at times). Prints the best of R rounds
# and the median of the R new/old ratios of back-to-back runs (robust to the VM's slow
# and fast phases, which last seconds to minutes).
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
declare -A best ratios
for _ in $(seq "$rounds"); do
  for cfg in "1 0" "1 1" "2 0,1"; do
    declare -A got=()
    for b in "$old" "$new"; do
      read -r t c <<<"$cfg"
      v=$(run "$b" "$t" "$c")
      got[$b]=$v
      best["$b $cfg"]=$(awk -v a="${best["$b $cfg"]:-0}" -v b="$v" 'BEGIN {print (b > a) ? b : a}')
    done
    ratios[$cfg]+="$(awk -v a="${got[$old]}" -v b="${got[$new]}" 'BEGIN {printf "%.4f ", b / a}')"
  done
done
median() { tr ' ' '\n' | grep . | sort -g | awk '{v[NR] = $1} END {printf "%.3f (%.3f-%.3f)", (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2, v[1], v[NR]}'; }
printf "%-8s %-12s %-12s %-12s\n" build "1t@cpu0" "1t@cpu1" "2t@cpu0,1"
for b in "$old" "$new"; do
  tag=$([ "$b" = "$old" ] && echo old || echo new)
  printf "%-8s %-12s %-12s %-12s\n" "$tag" "${best["$b 1 0"]}" "${best["$b 1 1"]}" "${best["$b 2 0,1"]}"
done
printf "%-8s %-12s %-12s %-12s\n" new/old "$(median <<<"${ratios["1 0"]}")" "$(median <<<"${ratios["1 1"]}")" "$(median <<<"${ratios["2 0,1"]}")"
echo "atom-steps/s, best of $rounds rounds of $steps steps; new/old: median (range) of the rounds' ratios ($old vs $new)"
