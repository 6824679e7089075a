#!/usr/bin/env bash
# The batch script tests/slurm.rs submits (through sbatch-wait): docs/CLUSTER.md's script on
# this one node, with three ranks instead of one per node and the manager (the manager and two
# worker ranks on the two cores every machine of this project has), and the program and its
# arguments given by the test.
#SBATCH --job-name=pipov-test
#SBATCH --nodes=1
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=2
#SBATCH --time=5
set -euo pipefail
srun --mpi=pmix --nodes="$SLURM_NNODES" --ntasks=3 --ntasks-per-node=3 --overcommit \
  --cpus-per-task="$SLURM_CPUS_PER_TASK" --cpu-bind=none "$@"
