#!/bin/bash
# The ensemble benchmark side by side with its Python baselines, and the ratios.
#
# Install step (once): python3 -m pip install -r benches/baselines/requirements.txt
# Run from the repository root: bash benches/baselines/run.sh [N_NUMPY] [N_SCIPY]
set -euo pipefail
N_NUMPY=${1:-10000}
N_SCIPY=${2:-10}
OUT=target/baselines
mkdir -p "$OUT"
python3 -c "import numpy, scipy" 2>/dev/null || {
  echo "numpy/scipy missing: python3 -m pip install -r benches/baselines/requirements.txt" >&2
  exit 1
}
cargo run --release -q -- export-table bodies/rotor_case1.toml --samples "$N_NUMPY" --out "$OUT" -q
cargo bench -q --bench ensemble 2>/dev/null | tee "$OUT/rust.txt"
(cd "$OUT" && python3 ../../benches/baselines/baseline.py rotor_case1_table.csv rotor_case1_starts.csv 1e-3 "$N_NUMPY" "$N_SCIPY") | tee "$OUT/python.txt"
python3 - "$OUT/rust.txt" "$OUT/python.txt" <<'PY'
import sys
kv = {}
for path in sys.argv[1:]:
    for line in open(path):
        p = line.split()
        if len(p) == 2:
            try:
                kv[p[0]] = float(p[1])
            except ValueError:
                pass
print(f"ratio batched RK4 / numpy RK4 (trajectory-steps per second, one core each): "
      f"{kv['rust_traj_steps_per_s'] / kv['numpy_traj_steps_per_s']:.1f}x")
print(f"ratio per trajectory, scipy DOP853 rtol 1e-10 / batched RK4 on one core: "
      f"{kv['scipy_ms_per_trajectory'] / kv['rust_ms_per_trajectory_one_core']:.0f}x")
print(f"ratio per trajectory, scipy DOP853 rtol 1e-10 / the 10^4 capture on all cores: "
      f"{kv['scipy_ms_per_trajectory'] / kv['rust_ms_per_trajectory_all_cores']:.0f}x")
print(f"ratio per trajectory at matched accuracy, scipy DOP853 rtol 1e-10 / batched RK4 at 3 dt on one core: "
      f"{kv['scipy_ms_per_trajectory'] / kv['rust_ms_per_trajectory_one_core_at_3dt']:.0f}x")
print(f"accuracy (final G vs DOP853 rtol 1e-13/1e-12): scipy {kv['scipy_final_g_error']:.2e}, "
      f"numpy RK4 {kv['numpy_rk4_final_g_error']:.2e}, batched RK4 {kv['rust_rk4_final_g_error_at_1dt']:.2e} "
      f"(at 2dt {kv['rust_rk4_final_g_error_at_2dt']:.2e}, 3dt {kv['rust_rk4_final_g_error_at_3dt']:.2e})")
PY
