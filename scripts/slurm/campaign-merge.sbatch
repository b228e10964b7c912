#!/bin/bash
# The merge of the shards that scripts/slurm/campaign.sbatch wrote (docs/campaign.md, "Slurm"):
#
#   sbatch --dependency=afterok:$jid scripts/slurm/campaign-merge.sbatch out/
#
# joins OUT/shard-* into OUT/merged (runs.csv, summary.json, campaign.yaml, state.json, plots/).
# It refuses, with exit status 2, shards of different campaigns, overlapping shards and missing
# runs. Arguments after OUT go to flatquad-campaign merge (e.g. --no-plots).
#SBATCH --job-name=flatquad-campaign-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=flatquad-campaign-merge-%j.out
set -euo pipefail
if [[ $# -lt 1 ]]; then
  echo "usage: sbatch --dependency=afterok:JOBID $0 OUT [flatquad-campaign merge flags...]" >&2
  exit 2
fi
out=$1
shift
shopt -s nullglob
shards=("$out"/shard-*)
if [[ ${#shards[@]} -eq 0 ]]; then
  echo "error: no shard directories in $out" >&2
  exit 2
fi
exec "${FLATQUAD_CAMPAIGN:-flatquad-campaign}" merge "${shards[@]}" -o "$out/merged" "$@"
