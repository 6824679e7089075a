#!/usr/bin/env bash
# The array job tests/slurm.rs submits for farm tasks (docs/FARM.md's script on this one node):
# `sbatch --array=IDS pipov-task.sbatch PIPOV DIR` runs `PIPOV task DIR ID` for each id of the
# array, from the directory the plan was made in (sbatch's default working directory is the
# one it was submitted from).
#SBATCH --job-name=pipov-task
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=5
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
exec "$1" task "$2" "$SLURM_ARRAY_TASK_ID"
