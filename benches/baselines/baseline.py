"""Python baselines for the capture ensemble of `overturn` (see run.sh).

The same equation as the Rust code: dG/dt = G x (I^-1(tau) G - eps f(tau)), tau = eps t, with
A, B, C, f on the nodes written by `overturn export-table` and the same 4-point Lagrange cubic
between them; the same starts. Two baselines:

- numpy: classical RK4 at the same step, vectorised across all trajectories (lock step), the
  domains classified every 8 steps as in Rust;
- scipy: solve_ivp(method="DOP853", rtol=1e-10, atol=1e-10) one trajectory at a time, on a
  subset, with its accuracy against DOP853 at rtol 1e-13.

Prints one `key value` line per figure, read by run.sh, and writes the first 8 numpy final G
to numpy_final.txt next to the input tables.
"""
import csv
import os
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp


def load_table(path):
    segs = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            segs.setdefault(int(r["segment"]), []).append(
                [float(r[k]) for k in ("tau", "a", "b", "c", "f1", "f2", "f3")]
            )
    out = []
    for k in sorted(segs):
        rows = np.array(segs[k])
        tau0, step = rows[0, 0], rows[1, 0] - rows[0, 0]
        out.append((tau0, step, rows[:, 1:]))
    return out


def interp(table, tau):
    """[A, B, C, f1, f2, f3] at tau: the 4-point Lagrange cubic of the segment holding tau."""
    idx = 0
    for k, (tau0, _, _) in enumerate(table):
        if tau0 <= tau:
            idx = k
    tau0, step, rows = table[idx]
    n = rows.shape[0]
    x = (tau - tau0) / step
    i = int(min(max(np.floor(x) - 1, 0), n - 4))
    u = x - i
    u0, u1, u2, u3 = u, u - 1.0, u - 2.0, u - 3.0
    w = (-u1 * u2 * u3 / 6.0, u0 * u2 * u3 / 2.0, -u0 * u1 * u3 / 2.0, u0 * u1 * u2 / 6.0)
    return w[0] * rows[i] + w[1] * rows[i + 1] + w[2] * rows[i + 2] + w[3] * rows[i + 3]


def params(table, eps, t):
    v = interp(table, eps * t)
    return 1.0 / v[0], 1.0 / v[1], 1.0 / v[2], eps * v[3], eps * v[4], eps * v[5]


def domain(g1, g3, p):
    e = g1 * g1 * (p[0] - p[1]) + g3 * g3 * (p[2] - p[1])
    # 1..4 = D1..D4
    return np.where(e > 0, np.where(g3 > 0, 1, 4), np.where(g1 > 0, 2, 3))


def rk4_numpy(table, eps, g, t_end, dt):
    g1, g2, g3 = g[:, 0].copy(), g[:, 1].copy(), g[:, 2].copy()

    def rhs(a, b, c, p):
        w0 = a * p[0] - p[3]
        w1 = b * p[1] - p[4]
        w2 = c * p[2] - p[5]
        return b * w2 - c * w1, c * w0 - a * w2, a * w1 - b * w0

    n_steps = int(np.ceil(t_end / dt))
    h = t_end / n_steps
    p0 = params(table, eps, 0.0)
    for k in range(n_steps):
        t0 = k * h
        pm, p1 = params(table, eps, t0 + 0.5 * h), params(table, eps, t0 + h)
        k1 = rhs(g1, g2, g3, p0)
        k2 = rhs(g1 + 0.5 * h * k1[0], g2 + 0.5 * h * k1[1], g3 + 0.5 * h * k1[2], pm)
        k3 = rhs(g1 + 0.5 * h * k2[0], g2 + 0.5 * h * k2[1], g3 + 0.5 * h * k2[2], pm)
        k4 = rhs(g1 + h * k3[0], g2 + h * k3[1], g3 + h * k3[2], p1)
        g1 = g1 + h / 6.0 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0])
        g2 = g2 + h / 6.0 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1])
        g3 = g3 + h / 6.0 * (k1[2] + 2.0 * (k2[2] + k3[2]) + k4[2])
        if (k + 1) % 8 == 0:
            domain(g1, g3, p1)  # classified on the fly, as in Rust (the cost is counted)
        p0 = p1
    return np.stack([g1, g2, g3], axis=1), domain(g1, g3, p0), n_steps


def dop853_one(table, eps, g0, t_end, rtol):
    def f(t, g):
        p = params(table, eps, t)
        w0 = g[0] * p[0] - p[3]
        w1 = g[1] * p[1] - p[4]
        w2 = g[2] * p[2] - p[5]
        return [g[1] * w2 - g[2] * w1, g[2] * w0 - g[0] * w2, g[0] * w1 - g[1] * w0]

    r = solve_ivp(f, (0.0, t_end), g0, method="DOP853", rtol=rtol, atol=rtol)
    return r.y[:, -1], r.nfev


def main():
    table_path, starts_path, eps = sys.argv[1], sys.argv[2], float(sys.argv[3])
    n_numpy, n_scipy = int(sys.argv[4]), int(sys.argv[5])
    table = load_table(table_path)
    # The Rust default step: 2e-2 min C/|G| over 17 points of the span (|G| = 1 here).
    t_first, t_last = table[0][0], table[-1][0] + table[-1][1] * (table[-1][2].shape[0] - 1)
    c_min = min(interp(table, t_first + (t_last - t_first) * i / 16.0)[2] for i in range(17))
    dt = 2e-2 * c_min
    with open(starts_path) as f:
        g = np.array([[float(r["g1"]), float(r["g2"]), float(r["g3"])] for r in csv.DictReader(f)])
    t_end = 1.0 / eps  # tau in [0, 1]

    c0 = time.perf_counter()
    final, dom, n_steps = rk4_numpy(table, eps, g[:n_numpy], t_end, dt)
    wall = time.perf_counter() - c0
    print(f"numpy_trajectories {n_numpy}")
    print(f"numpy_steps {n_steps}")
    print(f"numpy_wall_s {wall:.4f}")
    print(f"numpy_traj_steps_per_s {n_numpy * n_steps / wall:.4e}")
    print(f"numpy_p12 {np.mean(dom == 2):.6f}")
    # Next to the input tables (run.sh's output folder), whatever the current directory.
    np.savetxt(os.path.join(os.path.dirname(table_path), "numpy_final.txt"), final[:8])

    c0 = time.perf_counter()
    finals = []
    for j in range(n_scipy):
        y, nfev = dop853_one(table, eps, g[j], t_end, 1e-10)
        finals.append(y)
    wall = time.perf_counter() - c0
    print(f"scipy_trajectories {n_scipy}")
    print(f"scipy_ms_per_trajectory {1e3 * wall / n_scipy:.3f}")
    # Accuracy of both against DOP853 at rtol 1e-13 on the first trajectories.
    k = min(4, n_scipy)
    ref = [dop853_one(table, eps, g[j], t_end, 1e-13)[0] for j in range(k)]
    err_scipy = max(np.linalg.norm(finals[j] - ref[j]) for j in range(k))
    err_numpy = max(np.linalg.norm(final[j] - ref[j]) for j in range(k))
    print(f"scipy_final_g_error {err_scipy:.3e}")
    print(f"numpy_rk4_final_g_error {err_numpy:.3e}")


if __name__ == "__main__":
    main()
