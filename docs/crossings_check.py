# The piecewise-linear separatrix-passage map (C5) of docs/crossings.md on exact rationals: every
# start domain, either sign of Θ; prints the probabilities of the next domains and the sequences
# of domains passed through. Python 3, standard library only.
from fractions import Fraction as F
SEG = {  # segment: (from saddle, to saddle, E>0 side, E<0 side)
  '12': (0, 1, 1, 2), '13': (1, 0, 1, 3), '42': (1, 0, 4, 2), '43': (0, 1, 4, 3)}
OUT = {(1,1):'13',(1,0):'12',(2,0):'12',(2,1):'42',(3,1):'13',(3,0):'43',(4,1):'42',(4,0):'43'}
def delta(seg, th, rho):
    return {'12': -(th+2*rho), '13': -(th-2*rho), '42': -(th-2*rho), '43': -(th+2*rho)}[seg]
def pos(d): return d in (1,4)
def run(d0, th, rho, steps=400, far=20):
    # start: E0 uniform in one loop length 2|θ| far from 0, at saddle 1 (l = π)
    L = 2*abs(th)
    if pos(d0): lo, hi = far*L, (far+1)*L
    else: lo, hi = -(far+1)*L, -far*L
    pieces = [(lo, hi, d0, 1, [d0])]
    for _ in range(steps):
        new = []
        for (a, b, d, s, path) in pieces:
            seg = OUT[(d, s)]
            _, s2, dp, dn = SEG[seg]
            x = delta(seg, th, rho)
            a2, b2 = a + x, b + x
            if b2 <= 0: new.append((a2, b2, dn, s2, path + ([dn] if dn != path[-1] else [])))
            elif a2 >= 0: new.append((a2, b2, dp, s2, path + ([dp] if dp != path[-1] else [])))
            else:
                new.append((a2, 0, dn, s2, path + ([dn] if dn != path[-1] else [])))
                new.append((0, b2, dp, s2, path + ([dp] if dp != path[-1] else [])))
        pieces = new
    out = {}
    for (a, b, d, s, path) in pieces:
        out[d] = out.get(d, 0) + (b - a)
    tot = sum(out.values())
    paths = {}
    for (a, b, d, s, path) in pieces:
        k = tuple(path); paths[k] = paths.get(k, 0) + (b - a)
    return {d: v / tot for d, v in sorted(out.items())}, {k: v/tot for k, v in paths.items()}
if __name__ == '__main__':
    for th, rho in [(F(1), F(1,5)), (F(1), F(3,4)), (F(1), F(7,5)), (F(1), F(-1,5)), (F(1),F(11,5))]:
        x = 2*rho/th
        print('D1, Θ=%s ρ=%s (2ρ/Θ=%s):' % (th, rho, x), run(1, th, rho)[0])
        print('D4, Θ=%s ρ=%s:' % (th, rho), run(4, th, rho)[0])
    for th, rho in [(F(-1), F(1,5)), (F(-1), F(3,4)), (F(-1), F(7,5)), (F(-1), F(-1,5)), (F(-1), F(11,5))]:
        print('D2, Θ=%s ρ=%s:' % (th, rho), run(2, th, rho)[0], run(2,th,rho)[1])
        print('D3, Θ=%s ρ=%s:' % (th, rho), run(3, th, rho)[0])
