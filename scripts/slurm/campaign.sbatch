#!/bin/bash
# One shard of a flatquad-campaign per Slurm array task (docs/campaign.md, "Slurm"). Submit it
# as an array 0..N-1 and the merge as a job that depends on it:
#
#   jid=$(sbatch --parsable --array=0-15 scripts/slurm/campaign.sbatch campaign.yaml out/)
#   sbatch --dependency=afterok:$jid scripts/slurm/campaign-merge.sbatch out/
#
# Task K of N writes OUT/shard-K with --shard K/N (N = the array's size, K counted from its first
# index), runs --jobs $SLURM_CPUS_PER_TASK runs at once, and always passes --resume: a task that
# is requeued or resubmitted after a time limit continues where it stopped (Slurm's SIGTERM at
# the limit stops the campaign after its runs in progress, with complete rows only). Arguments
# after OUT go to flatquad-campaign (e.g. --runs 100000). The executable is
# $FLATQUAD_CAMPAIGN, else flatquad-campaign from PATH.
#SBATCH --job-name=flatquad-campaign
#SBATCH --cpus-per-task=1
#SBATCH --output=flatquad-campaign-%A_%a.out
set -euo pipefail
if [[ $# -lt 2 || -z "${SLURM_ARRAY_TASK_ID:-}" ]]; then
  echo "usage: sbatch --array=0-(N-1) $0 CAMPAIGN.yaml OUT [flatquad-campaign flags...]" >&2
  exit 2
fi
campaign=$1
out=$2
shift 2
index=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
count=${SLURM_ARRAY_TASK_COUNT:?not an array job}
mkdir -p "$out"
exec "${FLATQUAD_CAMPAIGN:-flatquad-campaign}" "$campaign" -o "$out/shard-$index" \
  --shard "$index/$count" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume --no-plots "$@"
