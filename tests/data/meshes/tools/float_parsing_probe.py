#!/usr/bin/env python3
"""Show how MuJoCo 4.2 rounds OBJ and inline-XML vertex decimals to float32.

The three decimals below round differently under (A) tinyobjloader's old naive parser,
(B) correct decimal->double then ->float, (C) correct decimal->float. A box with half-extents
a<b<c centred at the origin compiles with mesh_pos=0 and mesh_quat=identity, so mesh_vert
shows the parsed floats unchanged."""
import os, tempfile
import numpy as np
import mujoco

A, B, C = "0.3552920669317245447869", "0.386613443493843065", "0.715282291173934912"
EXPECT = {"A naive->f32": (0.35529208183288574, 0.3866134583950043, 0.7152822613716125),
          "B f64->f32": (0.35529208183288574, 0.3866134285926819, 0.7152823209762573),
          "C direct f32": (0.35529205203056335, 0.3866134285926819, 0.7152822613716125)}

def box(a, b, c):
    V = [(sx + a, sy + b, sz + c) for sx in ("-", "") for sy in ("-", "") for sz in ("-", "")]
    idx = lambda ix, iy, iz: 4 * ix + 2 * iy + iz
    Q = [(idx(0,0,0),idx(0,0,1),idx(0,1,1),idx(0,1,0)),(idx(1,0,0),idx(1,1,0),idx(1,1,1),idx(1,0,1)),
         (idx(0,0,0),idx(1,0,0),idx(1,0,1),idx(0,0,1)),(idx(0,1,0),idx(0,1,1),idx(1,1,1),idx(1,1,0)),
         (idx(0,0,0),idx(0,1,0),idx(1,1,0),idx(1,0,0)),(idx(0,0,1),idx(1,0,1),idx(1,1,1),idx(0,1,1))]
    return V, Q

def main():
    V, Q = box(A, B, C)
    d = tempfile.mkdtemp()
    obj = os.path.join(d, "probe.obj")
    with open(obj, "w") as f:
        f.write("".join("v %s %s %s\n" % v for v in V) + "".join("f %d %d %d %d\n" % tuple(i + 1 for i in q) for q in Q))
    faces = " ".join(" ".join(map(str, (q[0], q[1], q[2], q[0], q[2], q[3]))) for q in Q)
    for label, asset in (("OBJ file", f'file="{obj}"'),
                         ("inline vertex=", f'vertex="{" ".join(" ".join(v) for v in V)}" face="{faces}"')):
        m = mujoco.MjModel.from_xml_string(f'<mujoco><asset><mesh name="m" {asset}/></asset>'
                                           '<worldbody><geom type="mesh" mesh="m"/></worldbody></mujoco>')
        got = tuple(float(x) for x in np.abs(m.mesh_vert).max(axis=0))
        which = [k for k, v in EXPECT.items() if v == got]
        print(f"{label}: mesh_pos={m.mesh_pos[0].tolist()} parsed={got} -> {which}")

if __name__ == "__main__":
    main()
