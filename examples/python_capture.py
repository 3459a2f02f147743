"""The worked example of docs/python.md: a shipped body's prediction, a capture ensemble and
the capture fractions against ε beside the theory's P₁,₂, P₁,₃ (a figure with matplotlib if
it is installed).

    pip install .                      # at the repository's root
    python examples/python_capture.py  # about 10 s on 2 cores
"""

import os
import sys

import overturn

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main() -> int:
    body = overturn.load(os.path.join(ROOT, "bodies", "rotor_case1.toml"))
    print(body)

    p = overturn.predict(body)
    print(f"τ* = {p.tau_star:.6f}, Case {p.case} (k = {p.k}): "
          f"P(into D2) = {p.p_into_d2:.4f}, P(into D3) = {p.p_into_d3:.4f}")

    # 2^14 Sobol starts on the batched engine at the body's ε.
    c = overturn.capture(body, samples=2**14, engine="batch", seed=1, progress=True)
    row = c["capture"].row(0)
    print(f"measured into D2: {row['p12_measured']:.4f} "
          f"[{row['p12_lo']:.4f}, {row['p12_hi']:.4f}] against {row['p12_predicted']:.4f}")
    samples = c["capture_samples"]
    print(f"{len(samples)} samples; columns: {', '.join(samples.columns[:8])}, …")

    # The fractions against ε: one sweep, one row per ε.
    eps = [4e-3, 2e-3, 1e-3, 5e-4]
    sweep = overturn.capture(body, samples=2**13, engine="batch", sweep="eps", values=eps,
                             no_samples=True, progress=True)
    t = sweep["capture"]
    for e, m, lo, hi, pred in zip(t["epsilon"], t["p12_measured"], t["p12_lo"], t["p12_hi"],
                                  t["p12_predicted"]):
        print(f"ε = {e:.1e}: into D2 {m:.4f} [{lo:.4f}, {hi:.4f}], theory {pred:.4f}")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure")
        return 0
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for d, color in (("12", "C0"), ("13", "C1")):
        m, lo, hi = t[f"p{d}_measured"], t[f"p{d}_lo"], t[f"p{d}_hi"]
        ax.errorbar(t["epsilon"], m, yerr=[m - lo, hi - m], fmt="o", color=color,
                    label=f"measured into D{d[1]}")
        ax.plot(t["epsilon"], t[f"p{d}_predicted"], "--", color=color,
                label=f"P₁,{d[1]} (theory)")
    ax.set_xscale("log")
    ax.set_xlabel("ε")
    ax.set_ylabel("fraction of starts")
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = os.path.join(os.getcwd(), "capture_against_eps.png")
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
