#!/usr/bin/env bash
# The whole grantraj chain at the paper's scale: memory, time and output sizes per stage.
#
# 1. Builds the trajectory: datasets/scenes/phi0.57_en0.7.toml with shear_rate = 5e-3,
#    prep_strain = 0.5, prod_strain = 20, snapshot_every = 100: 2001 frames x 8623 grains,
#    ~1.04 GB. --long: 20001 frames, ~10 GB, the cheap way (prod_strain = 2 with a frame
#    every step: 20000 steps, 4 minutes on one core); --long-strain: prod_strain = 200
#    at a frame every 100 steps (2 million steps, hours). A run.h5 already in
#    --work made from the same scene is reused.
# 2. The pipe chain  unshear run.h5 | vpdf | msd-tensor -o r_pipe.h5, each stage under
#    /usr/bin/time -v, and the chain's wall time. With --rounds K, it and step 3's first
#    three stages run K times, alternating which goes first, each after a sync; the
#    ratios reported are medians (the disk of a shared VM is noisy: single rounds of
#    the same chain vary by 2x).
# 3. The file chain  unshear -> u.h5 -> vpdf -> v.h5 -> msd-tensor -> r_file.h5, then
#    ktcompare -> k.h5 -> spectrum -> s.h5 -> integral-length -> i.h5 -> q6 --every 20 -> q.h5.
# 4. The time to read what msd-tensor reads (u.h5's nonaffine_displacement, in msd-tensor's
#    particle blocks under its default --memory 512M): bench_read_positions if built
#    (build-bench/bench/bench_read_positions), else the same read in h5py.
# 5. One Markdown table (peak RSS, wall, output and input size per stage) and the ratios.
# 6. Checks that every dataset under /observables is the same in r_pipe.h5 and r_file.h5.
#
# Usage: bench/pipeline_scale.sh [--grantraj build/tools/grantraj] [--threads 2]
#          [--work DIR] [--keep] [--long | --long-strain] [--no-compare] [--read-positions BIN]
#          [--rounds K] [--cache warm|cold|both]
# --cache: before each chain, warm reads run.h5 into the page cache (as when a user reruns
# an analysis; the default), cold drops the page cache (sync; drop_caches: needs root);
# both alternates warm and cold rounds and gives a median ratio for each.
# The default work dir is a new one under $TMPDIR, removed at the end unless --keep;
# a --work DIR is never removed. Needs /usr/bin/time (apt package `time`) and about 5 GB
# of disk at 2001 frames (run.h5, u.h5, the pipe's spools and r_pipe.h5; the other
# documents are kilobytes of results plus links). A binary that holds piped documents
# in memory (before the spool) needs ~21 GB at once: the script raises its own
# oom_score_adj so that the kernel kills this chain first, not other work.
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
grantraj=$repo/build/tools/grantraj
readpos=$repo/build-bench/bench/bench_read_positions
threads=2 work= keep=0 compare=1 prod=20 every=100 rounds=1 cache=warm
while (($#)); do
  case $1 in
    --grantraj) grantraj=$2; shift ;;
    --threads) threads=$2; shift ;;
    --work) work=$2; shift ;;
    --keep) keep=1 ;;
    --long) prod=2 every=1 ;;
    --long-strain) prod=200 ;;
    --no-compare) compare=0 ;;
    --read-positions) readpos=$2; shift ;;
    --rounds) rounds=$2; shift ;;
    --cache) cache=$2; shift ;;
    --prod-strain) prod=$2; shift ;;  # for testing: a short run (e.g. 2: 201 frames)
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "pipeline_scale: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
# msd-tensor's default diffusive window starts at a lag strain of 1 and has to fit in half
# of one of its 8 time blocks: a test run shorter than a strain of 16 gets a smaller one.
msd_args=()
awk -v p="$prod" 'BEGIN{exit !(p < 16)}' && msd_args=(--fit-strain 0.05,0.1)
grantraj=$(realpath "$grantraj")
[[ -x $grantraj ]] || { echo "pipeline_scale: no grantraj at $grantraj" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "pipeline_scale: needs /usr/bin/time (apt-get install time)" >&2; exit 2; }
if [[ -z $work ]]; then
  work=$(mktemp -d "${TMPDIR:-/tmp}/pipeline_scale.XXXXXX")
  ((keep)) || trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"
cd "$work"
echo 1000 > /proc/self/oom_score_adj 2>/dev/null || true  # inherited by every stage

now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN{print b - a}'; }
# run_stage NAME CMD...: CMD under /usr/bin/time -v (report in NAME.time, stderr in NAME.err).
run_stage() {
  local name=$1; shift
  /usr/bin/time -v -o "$name.time" "$@" 2> "$name.err"
}
# field NAME KEY: a value from NAME.time.
field() { sed -n "s/^\s*$2: //p" "$1.time" 2>/dev/null | head -1; }
wall_of() {  # "h:mm:ss" or "m:ss.ss" -> seconds
  field "$1" 'Elapsed (wall clock) time (h:mm:ss or m:ss)' | awk -F: '{s=0; for(i=1;i<=NF;i++) s=s*60+$i; printf "%.2f", s}'
}
size_of() { [[ -f $1 ]] && stat -L -c %s "$1" || echo -; }

# 1. The scene and the trajectory.
sed -e 's/^shear_rate = .*/shear_rate = 5e-3/' -e 's/^prep_strain = .*/prep_strain = 0.5/' \
    -e "s/^prod_strain = .*/prod_strain = $prod/" -e "s/^snapshot_every = .*/snapshot_every = $every/" \
    "$repo/datasets/scenes/phi0.57_en0.7.toml" > scene.toml.new
for kv in "shear_rate = 5e-3" "prep_strain = 0.5" "prod_strain = $prod" "snapshot_every = $every"; do
  grep -qx "$kv" scene.toml.new || { echo "pipeline_scale: the scene has no line '${kv%% =*} = ...'" >&2; exit 1; }
done
if [[ -f run.h5 && -f scene.toml ]] && cmp -s scene.toml scene.toml.new; then
  rm scene.toml.new
  echo "pipeline_scale: reusing $work/run.h5" >&2
  generated=0
else
  mv scene.toml.new scene.toml
  rm -f run.h5 run.h5.part run.h5.ckpt
  echo "pipeline_scale: generating $work/run.h5 (prod_strain $prod) ..." >&2
  run_stage generate "$grantraj" generate scene.toml -o run.h5 --threads "$threads"  # its summary: generate.err
  generated=1
fi

case $cache in
  warm|both) ;;
  cold) ;;
  *) echo "pipeline_scale: --cache warm, cold or both" >&2; exit 2 ;;
esac
if [[ $cache != warm ]] && ! { sync && echo 3 > /proc/sys/vm/drop_caches; } 2>/dev/null; then
  echo "pipeline_scale: --cache $cache needs a writable /proc/sys/vm/drop_caches (root)" >&2; exit 2
fi
# prepare_cache warm|cold: run.h5 in the page cache, or nothing in it.
prepare_cache() {
  sync
  if [[ $1 == warm ]]; then cat run.h5 > /dev/null; else echo 3 > /proc/sys/vm/drop_caches; fi
}

# 2-3. The pipe chain and the file chain, --rounds times, alternating which goes first,
# each after a sync so that neither inherits the other's dirty pages. The table shows
# the last round; the ratio is the median over the rounds.
pipe_chain() {
  echo "pipeline_scale: pipe chain ..." >&2
  rm -f r_pipe.h5
  prepare_cache "$round_cache"
  local t0; t0=$(now)
  set +e
  run_stage p_unshear "$grantraj" unshear -q --threads "$threads" run.h5 |
    run_stage p_vpdf "$grantraj" vpdf -q --threads "$threads" |
    run_stage p_msd "$grantraj" msd-tensor -q --threads "$threads" "${msd_args[@]}" -o r_pipe.h5
  pipe_rc=("${PIPESTATUS[@]}")
  set -e
  pipe_wall=$(since "$t0")
}
declare -A rc
file_stage() {  # NAME TOOL INPUT OUTPUT [ARGS...]
  local name=$1 tool=$2 in=$3 out=$4; shift 4
  rm -f "$out"
  set +e
  run_stage "$name" "$grantraj" "$tool" -q --threads "$threads" "$in" -o "$out" "$@"
  rc[$name]=$?
  set -e
}
file_chain() {
  echo "pipeline_scale: file chain ..." >&2
  rm -f u.h5 v.h5 r_file.h5
  prepare_cache "$round_cache"
  local t0; t0=$(now)
  file_stage f_unshear unshear run.h5 u.h5
  file_stage f_vpdf vpdf u.h5 v.h5
  file_stage f_msd msd-tensor v.h5 r_file.h5 "${msd_args[@]}"
  file_wall=$(since "$t0")
}
ratios=() rounds_text=() msd_walls=() warm_ratios=() cold_ratios=()
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END{print (NR % 2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
for ((round = 1; round <= rounds; ++round)); do
  round_cache=$cache
  # both: warm, warm, cold, cold, ... so that each cache state has both orders
  [[ $cache == both ]] && { (((round - 1) / 2 % 2)) && round_cache=cold || round_cache=warm; }
  if ((round % 2)); then pipe_chain; file_chain; else file_chain; pipe_chain; fi
  r=$(awk -v p="$pipe_wall" -v f="$file_wall" 'BEGIN{printf "%.3f", p / f}')
  ratios+=("$r")
  if [[ $round_cache == warm ]]; then warm_ratios+=("$r"); else cold_ratios+=("$r"); fi
  rounds_text+=("$(printf '%.2f/%.2f (%s)' "$pipe_wall" "$file_wall" "$round_cache")")
  msd_walls+=("$(wall_of f_msd)")
done
ratio_median=$(median "${ratios[@]}")
file_stage ktcompare ktcompare r_file.h5 k.h5
file_stage spectrum spectrum k.h5 s.h5
file_stage integral integral-length s.h5 i.h5
file_stage q6 q6 i.h5 q.h5 --every 20

# 4. Reading what msd-tensor reads.
if [[ -x $readpos ]]; then
  read_how="bench_read_positions u.h5 --memory 512M ($readpos)"
  read_s=$("$readpos" u.h5 --memory 512M | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["read"])')
else
  read_how="h5py, msd-tensor's blocks of 512M / (T * 24 B) particles"
  read_s=$(/usr/bin/python3 - <<'EOF'
import time, h5py
with h5py.File("u.h5", "r") as f:
    dapl = h5py.h5p.create(h5py.h5p.DATASET_ACCESS)
    dapl.set_chunk_cache(0, 0, 1.0)  # as io::TrajectoryReader
    v = h5py.Dataset(h5py.h5d.open(f.id, b"/particles/all/nonaffine_displacement/value", dapl=dapl))
    t, n, _ = v.shape
    p = max(1, min(n, (512 << 20) // (t * 24)))
    t0 = time.perf_counter()
    for p0 in range(0, n, p):
        v[:, p0:min(n, p0 + p)]
    print(time.perf_counter() - t0)
EOF
)
fi

# 5. The table.
frames=$(/usr/bin/python3 -c 'import h5py,sys; print(h5py.File(sys.argv[1],"r")["/particles/all/position/value"].shape[0])' run.h5)
row() {  # NAME LABEL INPUT OUTPUT RC
  local mb wall out in ratio
  mb=$(field "$1" 'Maximum resident set size (kbytes)' | awk '{printf "%.0f", $1/1024}')
  wall=$(wall_of "$1")
  in=$(size_of "$3") out=$(size_of "$4")
  ratio=$(awk -v o="$out" -v i="$in" 'BEGIN{print (o+0>0 && i+0>0) ? sprintf("%.4f", o/i) : "-"}')
  echo "| $2 | ${5:-0} | ${mb:--} | ${wall:--} | $out | $in | $ratio |"
}
echo
echo "\`bench/pipeline_scale.sh --threads $threads\` ($frames frames; $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg); $("$grantraj" --version 2>&1 | head -1))"
echo
echo "| stage | exit | peak RSS MB | wall s | output bytes | input bytes | output/input |"
echo "|---|---:|---:|---:|---:|---:|---:|"
((generated)) && row generate generate - run.h5 0
row p_unshear "pipe: unshear" run.h5 - "${pipe_rc[0]}"
row p_vpdf "pipe: vpdf" - - "${pipe_rc[1]}"
row p_msd "pipe: msd-tensor" - r_pipe.h5 "${pipe_rc[2]}"
rss_sum=$(for s in p_unshear p_vpdf p_msd; do field $s 'Maximum resident set size (kbytes)'; done | awk '{s+=$1} END{printf "%.0f", s/1024}')
echo "| pipe chain (RSS: sum of the stages) | $(IFS=,; echo "${pipe_rc[*]}") | $rss_sum | $(printf %.2f "$pipe_wall") | $(size_of r_pipe.h5) | $(size_of run.h5) | - |"
row f_unshear "file: unshear" run.h5 u.h5 "${rc[f_unshear]}"
row f_vpdf "file: vpdf" u.h5 v.h5 "${rc[f_vpdf]}"
row f_msd "file: msd-tensor" v.h5 r_file.h5 "${rc[f_msd]}"
echo "| file chain (unshear, vpdf, msd-tensor) | - | - | $(printf %.2f "$file_wall") | $(size_of r_file.h5) | $(size_of run.h5) | - |"
row ktcompare "file: ktcompare" r_file.h5 k.h5 "${rc[ktcompare]}"
row spectrum "file: spectrum" k.h5 s.h5 "${rc[spectrum]}"
row integral "file: integral-length" s.h5 i.h5 "${rc[integral]}"
row q6 "file: q6 --every 20" i.h5 q.h5 "${rc[q6]}"
echo "| read msd-tensor's input (u.h5 displacements) | - | - | $(printf %.2f "$read_s") | - | - | - |"
echo
msd_wall=$(median "${msd_walls[@]}")
echo "- pipe-chain wall / file-chain wall: median $(printf %.2f "$ratio_median") over $rounds round(s) (pipe/file s: ${rounds_text[*]})"
((${#warm_ratios[@]})) && echo "  - warm page cache: median $(printf %.2f "$(median "${warm_ratios[@]}")") over ${#warm_ratios[@]} round(s)"
((${#cold_ratios[@]})) && echo "  - cold page cache: median $(printf %.2f "$(median "${cold_ratios[@]}")") over ${#cold_ratios[@]} round(s)"
awk -v m="$msd_wall" -v r="$read_s" -v how="$read_how" -v k="$rounds" -v all="${msd_walls[*]}" 'BEGIN{
  printf "- msd-tensor wall / displacement read: %.2f (median wall %.2f s over %d round(s): %s; read %.2f s by %s)\n", m / r, m, k, all, r, how }'
# What an analysis output writes against the document it carries: the input file and
# every file that one refers to (a derived output is its results plus links).
doc_size() { /usr/bin/python3 - "$1" <<'EOF'
import os, sys, h5py
def refs(path, seen):
    path = os.path.normpath(path)
    if path in seen or not os.path.exists(path):
        return
    seen.add(path)
    def walk(g):
        for name in g:
            link = g.get(name, getlink=True)
            if isinstance(link, h5py.ExternalLink):
                refs(os.path.join(os.path.dirname(path), link.filename), seen)
            elif isinstance(link, h5py.HardLink) and isinstance(g[name], h5py.Group):
                walk(g[name])
    with h5py.File(path, "r") as f:
        walk(f)
seen = set()
refs(sys.argv[1], seen)
print(sum(os.path.getsize(p) for p in seen))
EOF
}
echo "- each analysis output against the document it carries (its input and the files that refers to):"
for s in "vpdf u.h5 v.h5" "msd-tensor v.h5 r_file.h5" "ktcompare r_file.h5 k.h5" "spectrum k.h5 s.h5" \
         "integral-length s.h5 i.h5" "q6 i.h5 q.h5"; do
  set -- $s
  [[ -f $2 && -f $3 ]] || { echo "  - $1: missing"; continue; }
  awk -v n="$1" -v i="$(doc_size "$2")" -v o="$(size_of "$3")" \
    'BEGIN{printf "  - %s: %.0f bytes written, %.4f %% of the %.0f bytes carried\n", n, o, 100 * o / i, i}'
done
((generated)) && echo "- generate: $(tail -1 generate.err)"
awk '/Command terminated by signal/ {print "- " FILENAME ": " $0}' ./*.time || true

# 6. The observables of both chains, compared exactly (bytes, shape, dtype).
if ((compare)) && [[ -f r_pipe.h5 && -f r_file.h5 ]]; then
  # Every /observables dataset, links followed (h5py's visititems does not follow them).
  echo "- /analysis and /observables, pipe vs file chain: $(/usr/bin/python3 "$repo/tests/cli/compare_observables.py" r_pipe.h5 r_file.h5 --prefix /analysis --prefix /observables | tail -1)"
elif ((compare)); then
  echo "- /observables not compared: r_pipe.h5 or r_file.h5 is missing"
fi
((keep)) && echo "pipeline_scale: kept $work" >&2
exit 0
