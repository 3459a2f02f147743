#!/usr/bin/env python3
r"""Generate ``tests/data/action_reference.csv``: high-precision reference
values of the Euler--Poinsot action near the separatrix.

How to run (from the crate root, /work/main)::

    pip install mpmath==1.3.0
    python3 tests/data/make_action_reference.py

The script is deterministic (no randomness, fixed precision, fixed parameter
lists), needs nothing but mpmath, and runs in well under a minute.  It
overwrites ``tests/data/action_reference.csv`` next to itself.

Definitions
-----------
Free rigid body in Andoyer--Deprit variables (l, L), principal moments
A > B > C > 0, angular momentum magnitude G > 0::

    H0(l, L) = 1/2 * a(l) * (G^2 - L^2) + L^2 / (2C),
    a(l)     = sin(l)^2 / A + cos(l)^2 / B.

Separatrix energy H_B = G^2 / (2B); energy offset E = h - H_B on the level
H0 = h.  Solving the level curve for L::

    L(l)^2 = (2h - a(l) G^2) / (1/C - a(l)).

The action I(h):

* E > 0 (domains D1/D4, ``side = above``): the level curve is a graph over
  the whole circle, and

      I = (1/(2 pi)) * integral_0^{2 pi} |L(l)| dl.

* E < 0 (domains D2/D3, ``side = below``): the level curve is a closed oval
  around l = pi/2 (and its mirror around 3 pi/2), and

      I = (1/(2 pi)) * (area of the oval)
        = (1/(2 pi)) * 2 * integral_{l1}^{pi - l1} L(l) dl,

  with L >= 0 on [l1, pi - l1], sin(l1)^2 = -2E / (G^2 (1/B - 1/A)).

* At the separatrix both tend to S/(2 pi), S = 4 G arcsin(k),
  k^2 = (1/B - 1/A) / (1/C - 1/A).

CSV columns: ``A,B,C,G,delta,side,action,s_over_2pi`` with
delta = E / H_B (an exact decimal; E = delta * G^2/(2B) is formed in mpmath
from the decimal string), ``action`` = I and ``s_over_2pi`` = S/(2 pi), both
printed with 30 significant digits in scientific notation.  Lines starting
with ``#`` are comments.  Deltas outside the physical range
E in (G^2/(2A) - H_B, G^2/(2C) - H_B), i.e. delta in (B/A - 1, B/C - 1), are
skipped (this removes delta = -1e-1 for the set (2, 1.875, 0.5, 1)).

Method
------
Everything is done with mp.dps = 60 (output is rounded to 30 digits).

Method Q (primary: direct quadrature of the integrals as defined above).
L(l) is evaluated literally from the level-curve formula
L^2 = (2h - a(l) G^2)/(1/C - a(l)) with h = H_B + E; the 60-digit working
precision absorbs the cancellation in 2h - a(l) G^2 (|delta| >= 1e-12).

* E > 0: the integral over the full period [0, 2 pi] is evaluated with
  mpmath.quad (tanh-sinh).  The integrand has a near-cusp at l = 0, pi, 2 pi
  (|L| ~ sqrt(c0 (l - l_c)^2 + const * E), with complex branch points at
  distance w0 = sqrt(2E/(G^2 (1/B - 1/A))) from the real axis), so the
  interval is split at 0, pi/2, pi, 3pi/2, 2pi and additionally at the
  geometric ladder of points l_c +- w0 * 4^j (j = 0, 1, ...) around each cusp;
  every sub-interval then sees its nearest singularity at a distance
  comparable to its length.

* E < 0: substitute l = pi/2 - (pi/2 - l1) cos(phi), phi in [0, pi].  Since
  L^2 has simple zeros at l1 and pi - l1, L(l) dl/dphi = L * (pi/2 - l1)
  sin(phi) is analytic in phi on [0, pi] (the square-root endpoint behaviour
  is removed).  For small |E| there is a nearby branch point (from the zero
  of L^2 at l = -l1) at distance ~ 2 sqrt(l1/(pi/2 - l1)) from phi = 0 (and
  from phi = pi), so the phi interval is again split along a geometric
  ladder of that size near both ends.

Method C (independent check: closed form derived by hand, evaluated with
mpmath's Carlson functions elliprf / elliprj).  Write s = sin^2 l,
d = 1/B - 1/A, c = 1/C - 1/B, Q = c + d = 1/C - 1/A, q = d/Q = k^2,
P = G^2 d + 2E.  Then L^2 = (G^2 d s + 2E)/(c + d s) and, with
theta = pi/2 - l, x = sin^2 theta,

    L^2 = (P/Q) (1 - p x)/(1 - q x),    p = G^2 d / P.

* E > 0 (0 < q < p < 1).  I = (2/pi) sqrt(P/Q) int_0^{pi/2}
  sqrt((1-px)/(1-qx)) dtheta.  The Moebius substitution
  x = (1 - y)/(1 - p y), y = sin^2 phi, turns this into
  (1-p)/sqrt(1-q) * Pi(p | m), m = (p - q)/(1 - q), so

      I = (2/pi) sqrt(P/Q) (1-p)/sqrt(1-q)
          * [ R_F(0, 1-m, 1) + (p/3) R_J(0, 1-m, 1, 1-p) ],

  with 1 - p = 2E/P, 1 - q = c/Q, 1 - m = (1-p)/(1-q) formed without
  cancellation.

* E < 0.  Put s1 = -2E/(G^2 d) = sin^2 l1, x1 = 1 - s1.  Scaling x = x1 y and
  then y = (1 - z)/(1 - x1 z) gives I = (2/pi) G k s1/sqrt(1 - q x1)
  * [Pi(x1 | m) - K(m)], m = x1 (1-q)/(1 - q x1), i.e.

      I = (2 G k / (3 pi)) * s1 x1 / sqrt(1 - q x1)
          * R_J(0, s1/(1 - q x1), 1, s1).

The script asserts |Q - C| / |C| < 1e-30 for every row (in practice the
agreement is ~1e-50) and prints the worst disagreement, writes method Q's
value to the CSV, and asserts that |I - S/(2 pi)| decreases strictly as
|delta| decreases on each side of the separatrix, and that I approaches
S/(2 pi) from above (E > 0) / below (E < 0).
"""

import os

import mpmath
from mpmath import mp, mpf

mp.dps = 60

# (A, B, C, G) as exact decimal strings (all exactly representable in binary).
PARAMETER_SETS = [
    ("3", "2", "1", "1"),
    ("1.5", "1.25", "1", "2"),
    ("4", "1.5", "1.25", "0.75"),
    ("2", "1.875", "0.5", "1"),
]

# |delta| values, exact decimals; each is used with both signs.
MAGNITUDES = ["1e-1", "1e-2", "1e-3", "1e-4", "1e-6", "1e-7", "1e-8",
              "1e-9", "1e-10", "1e-11", "1e-12"]

CHECK_TOL = mpf("1e-30")
OUT_DIGITS = 30


def fmt(x, digits=OUT_DIGITS):
    """x with `digits` significant digits, always in scientific notation."""
    s = mpmath.nstr(x, digits, min_fixed=1, max_fixed=0, strip_zeros=False)
    if "e" not in s:
        s += "e+0"
    return s


def geometric_ladder(lo, hi, w, ratio=4):
    """Points lo + w*ratio^j (j >= 0) strictly inside (lo, hi)."""
    pts = []
    t = w
    while lo + t < hi:
        pts.append(lo + t)
        t *= ratio
    return pts


def L_of_l(l, A, B, C, G, h):
    """L(l) >= 0 from the level curve H0(l, L) = h (literal formula)."""
    a = mpmath.sin(l) ** 2 / A + mpmath.cos(l) ** 2 / B
    L2 = (2 * h - a * G ** 2) / (1 / C - a)
    if L2 < 0:
        # Only possible through rounding at the very end points (E < 0).
        assert L2 > -mpf(10) ** (-mp.dps + 10), L2
        return mpf(0)
    return mpmath.sqrt(L2)


def action_quadrature(A, B, C, G, E):
    """Method Q: direct quadrature of the defining integrals."""
    h = G ** 2 / (2 * B) + E
    d = 1 / B - 1 / A
    f = lambda l: L_of_l(l, A, B, C, G, h)
    pi = mp.pi
    if E > 0:
        w0 = mpmath.sqrt(2 * E / (G ** 2 * d))  # near-cusp width
        pts = set()
        for lc in (0, pi, 2 * pi):
            pts.add(lc)
            for p in geometric_ladder(0, pi / 2, w0):
                if lc + p < 2 * pi:
                    pts.add(lc + p)
                if lc - p > 0:
                    pts.add(lc - p)
        pts.update([pi / 2, 3 * pi / 2])
        pts = sorted(pts)
        integral = mpmath.quad(f, pts)
        return integral / (2 * pi)
    else:
        s1 = -2 * E / (G ** 2 * d)
        l1 = mpmath.asin(mpmath.sqrt(s1))
        w = pi / 2 - l1
        # analytic integrand in phi
        g = lambda phi: f(pi / 2 - w * mpmath.cos(phi)) * w * mpmath.sin(phi)
        # nearby branch point at |phi| ~ 2 sqrt(l1 / w) from each end
        r = 2 * mpmath.sqrt(l1 / w)
        pts = set([mpf(0), pi / 2, pi])
        for p in geometric_ladder(0, pi / 2, r / 4):
            pts.add(p)
            pts.add(pi - p)
        pts = sorted(pts)
        integral = mpmath.quad(g, pts)
        return 2 * integral / (2 * pi)


def action_carlson(A, B, C, G, E):
    """Method C: hand-derived closed form in Carlson symmetric integrals."""
    d = 1 / B - 1 / A
    c = 1 / C - 1 / B
    Q = c + d
    q = d / Q
    k = mpmath.sqrt(q)
    pi = mp.pi
    if E > 0:
        P = G ** 2 * d + 2 * E
        p = G ** 2 * d / P
        one_m_p = 2 * E / P
        one_m_q = c / Q
        one_m_m = one_m_p / one_m_q
        bracket = (mpmath.elliprf(0, one_m_m, 1)
                   + p / 3 * mpmath.elliprj(0, one_m_m, 1, one_m_p))
        return 2 / pi * mpmath.sqrt(P / Q) * one_m_p / mpmath.sqrt(one_m_q) * bracket
    else:
        s1 = -2 * E / (G ** 2 * d)
        x1 = 1 - s1
        den = 1 - q * x1
        return (2 * G * k / (3 * pi) * s1 * x1 / mpmath.sqrt(den)
                * mpmath.elliprj(0, s1 / den, 1, s1))


def separatrix_value(A, B, C, G):
    k = mpmath.sqrt((1 / B - 1 / A) / (1 / C - 1 / A))
    return 4 * G * mpmath.asin(k) / (2 * mp.pi)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out_path = os.path.join(here, "action_reference.csv")

    rows = []
    worst = mpf(0)
    worst_where = None
    for (sA, sB, sC, sG) in PARAMETER_SETS:
        A, B, C, G = mpf(sA), mpf(sB), mpf(sC), mpf(sG)
        assert A > B > C > 0 and G > 0
        HB = G ** 2 / (2 * B)
        Emin = G ** 2 / (2 * A) - HB
        Emax = G ** 2 / (2 * C) - HB
        s2pi = separatrix_value(A, B, C, G)
        per_side = {"above": [], "below": []}
        for mag in MAGNITUDES:
            for sign in ("", "-"):
                sdelta = sign + mag
                delta = mpf(sdelta)
                E = delta * HB
                if not (Emin < E < Emax):
                    print("skip (A,B,C,G)=(%s,%s,%s,%s) delta=%s: outside physical range"
                          % (sA, sB, sC, sG, sdelta))
                    continue
                side = "above" if delta > 0 else "below"
                iq = action_quadrature(A, B, C, G, E)
                ic = action_carlson(A, B, C, G, E)
                rel = abs(iq - ic) / abs(ic)
                if rel > worst:
                    worst, worst_where = rel, (sA, sB, sC, sG, sdelta)
                assert rel < CHECK_TOL, (sA, sB, sC, sG, sdelta, iq, ic)
                per_side[side].append((abs(delta), iq))
                rows.append((sA, sB, sC, sG, sdelta, side, iq, s2pi, delta))

        # Sanity: approach to the separatrix value, monotone in |delta|.
        for side, vals in per_side.items():
            vals.sort(key=lambda t: -t[0])  # decreasing |delta|
            diffs = [abs(v - s2pi) for (_, v) in vals]
            for (_, v) in vals:
                assert (v > s2pi) if side == "above" else (v < s2pi), (sA, side)
            for i in range(1, len(diffs)):
                assert diffs[i] < diffs[i - 1], (sA, sB, sC, sG, side, i)

    # Order rows: per set, above then below, decreasing |delta|.
    set_index = {s: i for i, s in enumerate(PARAMETER_SETS)}
    rows.sort(key=lambda r: (set_index[r[:4]], r[5] != "above", -abs(r[8])))

    with open(out_path, "w", newline="\n") as fh:
        fh.write("# generated by: pip install mpmath==%s && "
                 "python3 tests/data/make_action_reference.py "
                 "(mpmath %s, mp.dps=%d)\n"
                 % (mpmath.__version__, mpmath.__version__, mp.dps))
        fh.write("A,B,C,G,delta,side,action,s_over_2pi\n")
        for (sA, sB, sC, sG, sdelta, side, iq, s2pi, _) in rows:
            fh.write(",".join([sA, sB, sC, sG, sdelta, side, fmt(iq), fmt(s2pi)]) + "\n")

    digits = -mpmath.log10(worst) if worst > 0 else mpf("inf")
    print("rows written: %d -> %s" % (len(rows), out_path))
    print("worst relative disagreement quadrature vs Carlson: %s (%s digits) at %s"
          % (mpmath.nstr(worst, 5), mpmath.nstr(digits, 4), worst_where))
    print("mpmath %s" % mpmath.__version__)


if __name__ == "__main__":
    main()
