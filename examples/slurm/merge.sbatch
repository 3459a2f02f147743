#!/bin/bash
# The tables of the run from its shards, once every array task has succeeded
# (sbatch --dependency=afterok:<array job id>). The same bytes as the run on one machine; an
# incomplete set of shards is refused with the missing sample ranges named.
#SBATCH --job-name=overturn-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=00:20:00
#SBATCH --output=overturn-merge-%j.log
set -euo pipefail
OVERTURN=${OVERTURN:-overturn}
OUT=${OUT:-results/cluster}
"$OVERTURN" merge "$OUT"
