#!/usr/bin/env bash
# A Slurm job array that repairs one dataset in N parts, one per array task, and merges them when the
# last part is done, into the file a single machine would write (byte for byte).
#
#   sbatch --array=0-7 examples/cluster/slurm_repair_array.sh corpus.h5 corpus.clean.h5
#
# Each task runs `declash repair --part auto`, which reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT
# (or _MIN/_MAX), so the array's size is the number of parts. The task that completes the set (counted
# under flock in the parts folder, on a file system every node sees) runs `declash merge`. A task that
# fails or is killed leaves no part file; resubmit that task alone (sbatch --array=5 ...) to complete the
# set. Extra repair flags go in DECLASH_FLAGS (e.g. "--method seed"); they must be the same for all tasks.
#SBATCH --job-name=declash-repair
#SBATCH --cpus-per-task=8
#SBATCH --output=declash-%A_%a.log
set -euo pipefail

input=${1:?usage: slurm_repair_array.sh INPUT.h5 OUTPUT.h5}
output=${2:?usage: slurm_repair_array.sh INPUT.h5 OUTPUT.h5}
parts=${DECLASH_PARTS_DIR:-$output.parts}
count=${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task (SLURM_ARRAY_TASK_COUNT unset)}
mkdir -p "$parts"

# this task's part; --force: a resubmitted task replaces what it wrote before
# shellcheck disable=SC2086
declash repair "$input" -o "$parts/part-$SLURM_ARRAY_TASK_ID.h5" --part auto --force --threads "${SLURM_CPUS_PER_TASK:-0}" \
  --quiet ${DECLASH_FLAGS:-}

# count the finished parts; the task that sees all of them merges
done_parts=$(
  flock "$parts/.lock" bash -c 'ls "$1"/part-*.h5 | wc -l' _ "$parts"
)
if [ "$done_parts" -eq "$count" ]; then
  flock "$parts/.lock" bash -c '[ -e "$2" ] || declash merge "$1"/part-*.h5 -o "$2" --quiet' _ "$parts" "$output"
fi
