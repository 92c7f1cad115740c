#!/usr/bin/env bash
# The analyses at -np 1 and -np 2 side by side (docs/scaling.md): per tool the job's wall
# time, and per rank its wall, CPU, peak RSS and grain-frames read (GRANTRAJ_RANK_STATS).
# Rounds alternate the order; one process with --threads 2 runs beside as the OpenMP
# alternative on the same two cores.
# usage: bench/mpi_scaling.sh GRANTRAJ TRAJECTORY WORKDIR [ROUNDS]
#   e.g. grantraj generate datasets/scenes/phi0.57_en0.7.toml --set run.prod_strain=2 -o /var/tmp/grantraj-mpi/paper.h5
#        bench/mpi_scaling.sh build/tools/grantraj /var/tmp/grantraj-mpi/paper.h5 /var/tmp/grantraj-mpi 2
set -euo pipefail
G=$(realpath "$1")
TRAJ=$(realpath "$2")
W=$3
ROUNDS=${4:-2}
mkdir -p "$W"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 GRANTRAJ_RANK_STATS=1
U=$W/unsheared.h5
[[ -e $U ]] || "$G" unshear -q "$TRAJ" -o "$U"
# msd-tensor shares particle blocks: 8M of --memory makes about ten at 8623 x 201.
declare -A ARGS=([msd-tensor]="$U --memory 8M --blocks 4 --fit-strain 0.1,0.4" [vpdf]="$U" [spectrum]="$U" [integral-length]="$U" [q6]="$TRAJ")
now() { date +%s.%N; }
# run MODE TOOL: one job; prints MODE TOOL wall and each rank's line.
run() {
  local mode=$1 tool=$2 t0 t1 log=$W/$1-$2.log
  # shellcheck disable=SC2086
  local args=(${ARGS[$tool]} -q -o "$W/out-$mode-$tool.h5")
  local timed=(/usr/bin/time -f "rank-time wall=%e cpu=%U+%S rss_kb=%M")
  t0=$(now)
  case $mode in
    np1) mpirun -np 1 "${timed[@]}" "$G" "$tool" "${args[@]}" --threads 1 2>"$log" ;;
    np2) mpirun -np 2 --oversubscribe "${timed[@]}" "$G" "$tool" "${args[@]}" --threads 1 2>"$log" ;;
    threads2) "${timed[@]}" "$G" "$tool" "${args[@]}" --threads 2 2>"$log" ;;
  esac
  t1=$(now)
  printf '%s\t%s\t%.2f\t%s\n' "$mode" "$tool" "$(echo "$t1 - $t0" | bc)" \
    "$(grep -E 'rank-time|grantraj rank' "$log" | tr '\n' ' ')"
}
echo "# $(date -u +%FT%TZ) $(uname -n), $(nproc) cores, load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo -e "# mode\ttool\tjob_wall_s\tper-rank lines"
for r in $(seq "$ROUNDS"); do
  for tool in msd-tensor vpdf spectrum integral-length q6; do
    if ((r % 2)); then order=(np1 np2 threads2); else order=(np2 np1 threads2); fi
    for mode in "${order[@]}"; do run "$mode" "$tool"; done
  done
done
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
