#!/usr/bin/env bash
# The farm scripts on a real Slurm cluster of one node (tools/slurm/local-cluster.sh), as ctest runs
# them: a 4-task array (2 seeds x 2 tiles of the Cornell box) and its merge give the image that merging
# two whole-frame renders of those seeds gives (the path tracer's windows are bit-identical, so exactly);
# a corrupt part is refused naming it; a task cancelled mid-render leaves no part, the merge refuses to
# run naming the missing part, and --resume renders only it and completes the image; without --method,
# the plan is made once and every task renders what it chose. Every daemon the
# test started is stopped when it ends, failed or not. Prints the scheduler's overhead against running
# the same renders directly.
#   tests/slurm_cluster_test.sh MANYLIGHT_BINARY
set -euo pipefail
manylight=$(realpath "$1")
repo=$(realpath "$(dirname "$0")/..")
scene="$repo/scenes/cornell-box.gltf"
work=$(mktemp -d /tmp/manylight-slurm-test.XXXXXX)
cluster="$work/cluster"

fail() { echo "FAIL: $*" >&2; exit 1; }
cleanup() {
  local code=$?
  [ -n "${SLURM_CONF:-}" ] && scancel --quiet --full --user=root 2>/dev/null || true
  "$repo/tools/slurm/local-cluster.sh" stop "$cluster" || true
  if [ $code -ne 0 ]; then
    echo "--- logs ($work) ---" >&2
    tail -n 20 "$cluster"/*.log "$work"/*/logs/* 2>/dev/null >&2 || true
  fi
  rm -rf "$work"
  exit $code
}
trap cleanup EXIT

[ "$(id -u)" -eq 0 ] || { echo "SKIP: slurmd needs root"; exit 77; }
eval "$("$repo/tools/slurm/local-cluster.sh" start "$cluster")"
export SLURM_CONF

# State of job $1's tasks, one word per line (COMPLETED, CANCELLED, RUNNING, ...).
states() { scontrol show job "$1" -o 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2; }
# Waits (at most $2 seconds) until no task of job $1 is pending, running or finishing.
wait_job() {
  for _ in $(seq $(($2 * 10))); do
    states "$1" | grep -qE 'PENDING|RUNNING|CONFIGURING|COMPLETING' || return 0
    sleep 0.1
  done
  fail "job $1 still running after $2 s: $(states "$1" | sort | uniq -c | tr '\n' ' ')"
}
field() { sed -n "s/^$1=\([0-9]*\).*/\1/p" <<< "$2"; }
now() { date +%s%N; }
seconds_since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", (b - a) / 1e9 }'; }

# 1. Two seeds x two tiles, and the merge.
frame=(--width 32 --height 24)
render=(--method pt --spp 4 --validate)  # --validate: a validation error fails the render (exit 4)
start=$(now)
ids=$("$repo/tools/slurm/submit.sh" --job-dir "$work/job" --scene "$scene" --output "$work/job/frame.exr" \
  "${frame[@]}" --seeds 2 --tiles 2x1 --manylight "$manylight" --sbatch "--cpus-per-task=1" -- "${render[@]}")
echo "$ids"
render_job=$(field render_job "$ids") merge_job=$(field merge_job "$ids")
[ -n "$render_job" ] && [ -n "$merge_job" ] || fail "submit printed no job ids: $ids"
wait_job "$render_job" 120
wait_job "$merge_job" 60
cluster_seconds=$(seconds_since "$start")
[ "$(states "$render_job" | sort -u)" = COMPLETED ] || fail "render tasks: $(states "$render_job" | tr '\n' ' ')"
[ "$(states "$merge_job")" = COMPLETED ] || fail "merge job: $(states "$merge_job")"
[ -f "$work/job/frame.exr" ] || fail "no merged frame"

# The same renders directly, two at a time (the node's two task slots), and their merge.
mkdir -p "$work/direct"
start=$(now)
while IFS=$'\t' read -r index seed crop _; do
  "$manylight" render "$scene" "${frame[@]}" --seed "$seed" --crop "$crop" "${render[@]}" -o "$work/direct/part-$index.exr" > /dev/null 2>&1 &
  if [ $((index % 2)) -eq 1 ]; then wait; fi
done < "$work/job/manifest.tsv"
wait
"$manylight" merge "$work"/direct/part-*.exr -o "$work/direct/frame.exr" > /dev/null
direct_seconds=$(seconds_since "$start")

# Against the two seeds rendered whole: the same pixels.
for seed in 1 2; do
  "$manylight" render "$scene" "${frame[@]}" --seed $seed "${render[@]}" -o "$work/whole-$seed.exr" > /dev/null 2>&1
done
"$manylight" merge "$work/whole-1.exr" "$work/whole-2.exr" -o "$work/whole.exr" > /dev/null
comparison=$("$manylight" compare "$work/job/frame.exr" "$work/whole.exr" --json)
python3 - "$comparison" <<'EOF' || fail "the cluster's frame differs from the whole renders' merge: $comparison"
import json, sys
metrics = json.loads(sys.argv[1])
sys.exit(0 if metrics["rmse"] == 0 and metrics["mean_ratio"] == [1, 1, 1] else 1)
EOF
echo "cluster: 4 tasks and the merge in $cluster_seconds s; the same renders directly in $direct_seconds s"

# 2. A corrupt part: the merge refuses it, naming the file.
cp "$work/job/parts/part-3.exr" "$work/part-3.exr"
head -c 2000 "$work/part-3.exr" > "$work/job/parts/part-3.exr"
if message=$("$repo/tools/slurm/merge.sh" "$work/job" 2>&1); then fail "merged a truncated part"; fi
grep -q "parts/part-3.exr: cannot read EXR" <<< "$message" || fail "the refusal does not name the part: $message"
cp "$work/part-3.exr" "$work/job/parts/part-3.exr"

# 3. A task cancelled mid-render: no part, no merge, the merge refuses naming it, --resume completes it.
ids=$("$repo/tools/slurm/submit.sh" --job-dir "$work/faults" --scene "$scene" --output "$work/faults/frame.exr" \
  "${frame[@]}" --tiles 2x1 --task-time 6 --manylight "$manylight" --sbatch "--cpus-per-task=1" -- --method pt --spp 1 --validate)
render_job=$(field render_job "$ids") merge_job=$(field merge_job "$ids")
for _ in $(seq 300); do
  [ "$(states "$render_job" | grep -c RUNNING)" -eq 2 ] && break
  sleep 0.1
done
sleep 2
scancel "${render_job}_1"
wait_job "$render_job" 60
wait_job "$merge_job" 30
[ "$(states "$merge_job")" != COMPLETED ] || fail "the merge ran without part 1"
[ -f "$work/faults/parts/part-0.exr" ] || fail "task 0 left no part"
[ ! -e "$work/faults/parts/part-1.exr" ] || fail "the cancelled task left a part"
ls "$work/faults/parts" | grep -v '^part-0.exr$' && fail "the cancelled task left a file in parts/"
if message=$("$repo/tools/slurm/merge.sh" "$work/faults" 2>&1); then fail "merged without part 1"; fi
grep -q "parts/part-1.exr (task 1: seed 1, crop 16,0,32,24)" <<< "$message" || fail "the refusal does not name the part: $message"
ids=$("$repo/tools/slurm/submit.sh" --job-dir "$work/faults" --resume)
echo "$ids"
grep -q "tasks=1$" <<< "$(grep render_job <<< "$ids")" || fail "--resume did not submit task 1 alone: $ids"
wait_job "$(field render_job "$ids")" 60
wait_job "$(field merge_job "$ids")" 30
[ -f "$work/faults/frame.exr" ] || fail "--resume left no frame"
"$manylight" compare "$work/faults/frame.exr" "$work/whole-1.exr" --json > /dev/null || fail "the resumed frame is unreadable"

# 4. Without --method the automatic plan is made once for the whole frame, and every task gets the
#    method it chose (render refuses --method auto with --crop) beside the user's own options.
ids=$("$repo/tools/slurm/submit.sh" --job-dir "$work/planned" --scene "$scene" --output "$work/planned/frame.exr" \
  "${frame[@]}" --tiles 2x1 --manylight "$manylight" -- --validate --seed 7 2> "$work/planned.txt")
scancel "$(field render_job "$ids")" "$(field merge_job "$ids")"
planned=$(grep '^render_options=' "$work/planned/job.env")
grep -qE -- '--method (pt|vpl|vsl|mrcs) ' <<< "$planned" || fail "the tasks got no planned method: $planned"
grep -q -- '--validate --seed 7 ' <<< "$planned" || fail "the user's options were not kept: $planned"
grep -q "every task renders" "$work/planned.txt" || fail "submit did not say what the tasks render: $(cat "$work/planned.txt")"
echo "the cluster test passed"
