#!/usr/bin/env bash
# One task of submit.sh's job array: the (seed, tile) of line SLURM_ARRAY_TASK_ID of DIR/manifest.tsv,
# rendered into its part. manylight writes the part under a temporary name and renames it once whole,
# so a task cancelled or killed part-way leaves no part, and --resume renders it again.
#SBATCH --cpus-per-task=1
set -euo pipefail
job_dir=$1
# shellcheck source=/dev/null
source "$job_dir/job.env"
line=$(awk -F'\t' -v i="${SLURM_ARRAY_TASK_ID:?not a job array task}" '$1 == i' "$job_dir/manifest.tsv")
[ -n "$line" ] || { echo "render-task: no task $SLURM_ARRAY_TASK_ID in $job_dir/manifest.tsv" >&2; exit 1; }
IFS=$'\t' read -r index seed crop part <<< "$line"
budget=()
[ -n "$task_time" ] && budget=(--time "$task_time")
echo "render-task $index: seed $seed, crop $crop, on $(hostname)"
exec "$manylight_bin" render "$scene" --width "$width" --height "$height" --seed "$seed" --crop "$crop" \
  "${budget[@]}" "${render_options[@]}" -o "$job_dir/$part"
