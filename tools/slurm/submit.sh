#!/usr/bin/env bash
# Renders one frame on a Slurm cluster: a job array with one task per (seed, tile), each a
# `manylight render --seed S --crop ...` into DIR/parts, and a merge job that runs once every task has
# succeeded (afterok) and writes the frame. docs/farm.md says how to use it.
#
#   tools/slurm/submit.sh --job-dir DIR --scene SCENE.gltf --output OUT.exr --width W --height H
#                         [--seeds N] [--first-seed S] [--tiles COLUMNSxROWS] [--task-time SECONDS]
#                         [--manylight BINARY] [--sbatch "OPTIONS"] [-- RENDER OPTIONS...]
#   tools/slurm/submit.sh --job-dir DIR --resume [--sbatch "OPTIONS"]
#
# Without --method (or with --method auto), the automatic plan is made once for the whole frame here
# (manylight explain) and every task renders the options it prints. --task-time is each task's render
# budget (render --time: the iterations that fit); the task's Slurm limit is twice it and a minute more. Without it the render options decide the samples (--spp,
# --iterations), and every tile of a seed carries the same number. --resume submits again only the
# tasks whose part is missing (cancelled, failed, lost), then the merge. Prints the job ids:
#   render_job=ID tasks=LIST
#   merge_job=ID
set -euo pipefail
here=$(dirname "$(realpath "$0")")

job_dir="" scene="" output="" width="" height="" seeds=1 first_seed=1 tiles="1x1" task_time="" resume=0
manylight_bin=$(realpath -m "$here/../../build/manylight")
sbatch_options=""
render_options=()
while [ $# -gt 0 ]; do
  case $1 in
    --job-dir) job_dir=$2; shift 2 ;;
    --scene) scene=$(realpath "$2"); shift 2 ;;
    --output) output=$(realpath -m "$2"); shift 2 ;;
    --width) width=$2; shift 2 ;;
    --height) height=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --first-seed) first_seed=$2; shift 2 ;;
    --tiles) tiles=$2; shift 2 ;;
    --task-time) task_time=$2; shift 2 ;;
    --manylight) manylight_bin=$(realpath "$2"); shift 2 ;;
    --sbatch) sbatch_options=$2; shift 2 ;;
    --resume) resume=1; shift ;;
    --) shift; render_options=("$@"); break ;;
    *) echo "submit: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -n "$job_dir" ] || { echo "submit: --job-dir is needed" >&2; exit 2; }
job_dir=$(realpath -m "$job_dir")
command -v sbatch >/dev/null || { echo "submit: sbatch is not installed" >&2; exit 1; }

if [ $resume -eq 0 ]; then
  for value in scene output width height; do
    [ -n "${!value}" ] || { echo "submit: --$value is needed" >&2; exit 2; }
  done
  [[ $tiles =~ ^([0-9]+)x([0-9]+)$ ]] || { echo "submit: --tiles $tiles is not COLUMNSxROWS" >&2; exit 2; }
  columns=${BASH_REMATCH[1]} rows=${BASH_REMATCH[2]}
  [ "$columns" -ge 1 ] && [ "$columns" -le "$width" ] && [ "$rows" -ge 1 ] && [ "$rows" -le "$height" ] ||
    { echo "submit: --tiles $tiles does not fit a ${width}x$height frame" >&2; exit 2; }
  [ -e "$job_dir/manifest.tsv" ] && { echo "submit: $job_dir already holds a job (--resume completes it)" >&2; exit 2; }
  mkdir -p "$job_dir/parts" "$job_dir/logs"
  # The automatic plan (no --method, or --method auto) would decide each window from its own pilot's
  # timings, and render refuses it with --crop: plan the whole frame once here, and every task runs the
  # user's options (less --method auto) and those of the plan's the user did not give. The plan prints
  # only render settings; the user's scene and device options (--camera, --environment, --validate)
  # stay as given.
  method=auto given=" "
  for ((i = 0; i < ${#render_options[@]}; ++i)); do
    [ "${render_options[i]}" = --method ] && method=${render_options[i + 1]:-}
    [[ ${render_options[i]} == --* ]] && given+="${render_options[i]} "
  done
  if [ "$method" = auto ]; then
    echo "submit: planning the frame once (manylight explain)" >&2
    plan=$("$manylight_bin" explain "$scene" --width "$width" --height "$height" "${render_options[@]}" | sed -n 's/^render options: //p')
    [ -n "$plan" ] || { echo "submit: manylight explain printed no render options" >&2; exit 1; }
    read -ra planned <<< "$plan"
    options=()
    for ((i = 0; i < ${#render_options[@]}; ++i)); do
      if [ "${render_options[i]}" = --method ]; then i=$((i + 1)); else options+=("${render_options[i]}"); fi
    done
    given+="--width --height "  # every task's own
    given=${given/ --method / }  # the plan's --method replaces auto
    keep=0
    for word in "${planned[@]}"; do  # an option and the values after it, kept where the user gave no such option
      if [[ $word == --* ]]; then [[ $given == *" $word "* ]] && keep=0 || keep=1; fi
      [ $keep -eq 1 ] && options+=("$word")
    done
    render_options=("${options[@]}")
    echo "submit: every task renders ${render_options[*]}" >&2
  fi
  # What every task runs, written once: the tasks read it, so a resumed task renders what the others did.
  {
    printf 'manylight_bin=%q\nscene=%q\noutput=%q\nwidth=%q\nheight=%q\ntask_time=%q\n' \
      "$manylight_bin" "$scene" "$output" "$width" "$height" "$task_time"
    printf 'render_options=('
    printf '%q ' "${render_options[@]}"
    printf ')\n'
  } > "$job_dir/job.env"
  # One task per seed and tile: index, seed, crop, part. Tile edges at floor(k W / columns).
  index=0
  for ((s = first_seed; s < first_seed + seeds; ++s)); do
    for ((r = 0; r < rows; ++r)); do
      for ((c = 0; c < columns; ++c)); do
        x0=$((c * width / columns)) x1=$(((c + 1) * width / columns))
        y0=$((r * height / rows)) y1=$(((r + 1) * height / rows))
        printf '%d\t%d\t%d,%d,%d,%d\tparts/part-%d.exr\n' $index "$s" $x0 $y0 $x1 $y1 $index
        index=$((index + 1))
      done
    done
  done > "$job_dir/manifest.tsv"
fi
[ -f "$job_dir/manifest.tsv" ] || { echo "submit: $job_dir holds no job to resume" >&2; exit 2; }
# shellcheck source=/dev/null
source "$job_dir/job.env"

# The tasks whose part is not there.
tasks=""
while IFS=$'\t' read -r index _ _ part; do
  [ -f "$job_dir/$part" ] || tasks+="${tasks:+,}$index"
done < "$job_dir/manifest.tsv"

time_limit=()
[ -n "$task_time" ] && time_limit=(--time=$(((2 * ${task_time%.*} + 60 + 59) / 60)))
dependency=()
if [ -n "$tasks" ]; then
  # shellcheck disable=SC2086
  render_job=$(sbatch --parsable --job-name=manylight-render --array="$tasks" "${time_limit[@]}" \
    --output="$job_dir/logs/task-%a.txt" $sbatch_options "$here/render-task.sh" "$job_dir")
  render_job=${render_job%%;*}
  echo "render_job=$render_job tasks=$tasks"
  dependency=(--dependency=afterok:"$render_job" --kill-on-invalid-dep=yes)
fi
# shellcheck disable=SC2086
merge_job=$(sbatch --parsable --job-name=manylight-merge "${dependency[@]}" --output="$job_dir/logs/merge.txt" \
  $sbatch_options "$here/merge.sh" "$job_dir")
echo "merge_job=${merge_job%%;*}"
