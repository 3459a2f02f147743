#!/usr/bin/env bash
# MPI scaling on this machine (a build with --features mpi, mpirun on the path):
#  1. a rapier ensemble (symmetric, ε = 4e-3, 8 samples of 250 time units, one per chunk) at
#     R = 1 and 2 ranks of one thread each: wall time and efficiency T1/(R·TR);
#  2. the scheduler's cost per chunk: the batched engine on 20 000 cheap samples (ε = 0.1)
#     at R = 2 with chunks of 1 sample against chunks of 4096, (T1 − T4096)/20 000.
# Usage: bash benches/mpi_scaling.sh [BINARY] (default target/release/overturn).
set -euo pipefail
BIN=${1:-target/release/overturn}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
wall() { # seconds of wall time of a command, by /usr/bin/time
  /usr/bin/time -f %e -o "$tmp/t" "$@" > /dev/null 2>&1
  cat "$tmp/t"
}
run() { # ranks chunk engine samples eps body
  rm -rf "$tmp/out"
  wall mpirun --oversubscribe -n "$1" "$BIN" capture "bodies/$6.toml" -q --mpi --threads 1 \
    --mpi-chunk "$2" --engine "$3" --samples "$4" --eps "$5" --no-samples --out "$tmp/out"
}
echo "rapier ensemble, 8 samples, one per chunk:"
t1=$(run 1 1 full 8 4e-3 symmetric)
t2=$(run 2 1 full 8 4e-3 symmetric)
echo "  R = 1: $t1 s   R = 2: $t2 s   efficiency $(python3 -c "print(f'{$t1/(2*$t2):.3f}')")"
echo "scheduler cost per chunk (batched engine, 20 000 samples at ε = 0.1, R = 2):"
small=$(run 2 1 batch 20000 0.1 rotor_case1)
large=$(run 2 4096 batch 20000 0.1 rotor_case1)
echo "  chunks of 1: $small s   chunks of 4096: $large s   per chunk $(python3 -c "print(f'{($small-$large)/20000*1e6:.0f}')") µs"
rm -rf "$tmp"
