#!/usr/bin/env bash
# submit.sh's merge job (or run by hand): every part of DIR/manifest.tsv merged into the job's output.
# Refuses, naming them, when parts are missing: submit.sh --resume renders those again.
#SBATCH --cpus-per-task=1
set -euo pipefail
job_dir=$1
# shellcheck source=/dev/null
source "$job_dir/job.env"
parts=() missing=()
while IFS=$'\t' read -r index seed crop part; do
  if [ -f "$job_dir/$part" ]; then
    parts+=("$job_dir/$part")
  else
    missing+=("$part (task $index: seed $seed, crop $crop)")
  fi
done < "$job_dir/manifest.tsv"
if [ ${#missing[@]} -gt 0 ]; then
  echo "merge: ${#missing[@]} of $(wc -l < "$job_dir/manifest.tsv") parts are missing in $job_dir:" >&2
  printf '  %s\n' "${missing[@]}" >&2
  echo "merge: render them with tools/slurm/submit.sh --job-dir $job_dir --resume" >&2
  exit 1
fi
if [ ${#parts[@]} -eq 1 ]; then
  cp "${parts[0]}" "$output.partial-$$" && mv "$output.partial-$$" "$output"
else
  "$manylight_bin" merge "${parts[@]}" -o "$output"
fi
