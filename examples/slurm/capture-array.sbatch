#!/bin/bash
# One shard of a capture run per array task. Submit with
#   jobid=$(sbatch --parsable examples/slurm/capture-array.sbatch)
#   sbatch --dependency=afterok:$jobid examples/slurm/merge.sbatch
# from the repository (the body path and --out are relative to the submit directory).
# The shard comes from SLURM_ARRAY_TASK_ID, _MIN and _COUNT: no arithmetic here, and an
# array numbered 1-8 works as well as 0-7. A requeued task continues its partial file.
#SBATCH --job-name=overturn-capture
#SBATCH --array=0-7
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=overturn-capture-%A_%a.log
# The run's settings may be overridden from the environment (sbatch --export=ALL,SAMPLES=…).
set -euo pipefail
OVERTURN=${OVERTURN:-overturn}
BODY=${BODY:-bodies/rotor_case1.toml}
SAMPLES=${SAMPLES:-100000}
EPS=${EPS:-1e-3}
ENGINE=${ENGINE:-batch}
OUT=${OUT:-results/cluster}
"$OVERTURN" capture "$BODY" \
    --engine "$ENGINE" --samples "$SAMPLES" --eps "$EPS" --seed 1 \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --shard slurm --out "$OUT"
