#!/usr/bin/env python3
"""Probe MuJoCo 4.2.0's refusals and quirks for mesh geoms; prints verbatim messages.
Run with /tmp/mjvenv/bin/python from any directory; works in a temporary directory."""
import os, shutil, struct, tempfile
import numpy as np
import mujoco

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(HERE, "..", "tests_data")
CUBE_V = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
CUBE_F = "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"

def comp(asset, geom="", compiler=""):
    xml = (f'<mujoco>{compiler}<asset><mesh name="m" {asset}/></asset><worldbody><body>'
           f'<freejoint/><geom type="mesh" mesh="m" {geom}/></body></worldbody></mujoco>')
    try:
        m = mujoco.MjModel.from_xml_string(xml)
    except Exception as e:
        return "REFUSED: " + " | ".join(l for l in str(e).splitlines() if l.strip())
    return "ok: mass=%r ipos=%s inertia=%s" % (float(m.body_mass[1]), np.round(m.body_ipos[1], 12).tolist(),
                                               np.round(m.body_inertia[1], 9).tolist())

def w(fn, s):
    with open(fn, "w") as f:
        f.write(s)

def stl(fn, tris, count=None, header=b"bin", extra=b""):
    with open(fn, "wb") as f:
        f.write(header.ljust(80, b"\0")); f.write(struct.pack("<I", len(tris) if count is None else count))
        for t in tris:
            f.write(struct.pack("<3f", 0, 0, 0))
            for v in t: f.write(struct.pack("<3f", *v))
            f.write(b"\0\0")
        f.write(extra)

def main():
    d = tempfile.mkdtemp()
    os.chdir(d)
    print("MuJoCo", mujoco.__version__, "; default mesh inertia:",
          mujoco.MjSpec.from_string('<mujoco><asset><mesh name="m" vertex="0 0 0 1 0 0 0 1 0 0 0 1"/></asset></mujoco>').meshes[0].inertia)
    cube = CUBE_V + CUBE_F
    w("cube.obj", cube)
    V = [(0,0,0),(1,0,0),(1,1,0),(0,1,0),(0,0,1),(1,0,1),(1,1,1),(0,1,1)]
    T = [(0,3,2),(0,2,1),(4,5,6),(4,6,7),(0,1,5),(0,5,4),(1,2,6),(1,6,5),(2,3,7),(2,7,6),(3,0,4),(3,4,7)]
    tris = [[V[i] for i in t] for t in T]
    stl("cube.stl", tris)
    P = []
    def probe(label, *a, **k):
        print(f"{label}\n    {comp(*a, **k)}")
    # flat / zero volume
    w("flat.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    for mode in ("legacy", "exact", "convex", "shell"):
        probe(f"flat square, inertia={mode}, colliding geom", f'file="flat.obj" inertia="{mode}"')
        probe(f"flat square, inertia={mode}, contype=conaffinity=0", f'file="flat.obj" inertia="{mode}"',
              'contype="0" conaffinity="0"')
    for mode in ("legacy", "exact", "convex", "shell"):
        probe(f"cube with scale='0 1 1', inertia={mode}", f'file="cube.obj" scale="0 1 1" inertia="{mode}"')
    w("line.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\n")
    probe("4 collinear vertices, no faces", 'file="line.obj"')
    w("pt.obj", "v 1 1 1\nv 1 1 1\nv 1 1 1\nv 1 1 1\n")
    probe("4 colocated vertices", 'file="pt.obj"')
    w("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    probe("3 vertices", 'file="tri.obj"')
    probe("vertices only (no faces): convex hull used as faces", 'file="cube.obj"'.replace("cube.obj", "cv.obj")) if not w("cv.obj", CUBE_V) else None
    # shell
    probe("geom shellinertia=true on a mesh geom", 'file="cube.obj"', 'shellinertia="true"')
    probe("inertia=shell on the cube (mass = density * area)", 'file="cube.obj" inertia="shell"')
    probe("density=0", 'file="cube.obj"', 'density="0"')
    # winding
    w("rev1.obj", CUBE_V + CUBE_F.replace("f 5 6 7 8", "f 8 7 6 5"))
    w("revall.obj", CUBE_V + "".join("f " + " ".join(reversed(l.split()[1:])) + "\n" for l in CUBE_F.strip().split("\n")))
    for mode in ("legacy", "exact", "convex", "shell"):
        probe(f"cube, one face reversed, inertia={mode}", f'file="rev1.obj" inertia="{mode}"')
        probe(f"cube, all faces reversed, inertia={mode}", f'file="revall.obj" inertia="{mode}"')
    # STL
    stl("trunc.stl", tris, count=13)
    stl("extra.stl", tris, extra=b"\0\0\0\0")
    stl("zero.stl", [], count=0)
    open("short.stl", "wb").write(b"x" * 50)
    open("empty.stl", "wb").write(b"")
    stl("solidhdr.stl", tris, header=b"solid but binary")
    shutil.copy(os.path.join(DATA, "octa_ascii.stl"), "ascii.stl")
    for f in ("trunc.stl", "extra.stl", "zero.stl", "short.stl", "empty.stl", "solidhdr.stl", "ascii.stl"):
        probe(f"STL {f}", f'file="{f}"')
    trev = list(tris); trev[2] = [tris[2][0], tris[2][2], tris[2][1]]
    stl("rev.stl", trev)
    probe("binary STL, one triangle reversed, inertia=exact (STL vertices are merged)", 'file="rev.stl" inertia="exact"')
    # extensions / case / paths
    for ext in (".STL", ".Stl", ".OBJ", ".Obj", ".ply", ".off", ""):
        src = "cube.stl" if "s" in ext.lower() else "cube.obj"
        shutil.copy(src, "x" + ext)
        probe(f"file extension '{ext}'", f'file="x{ext}"')
    shutil.copy("cube.obj", "c.txt")
    probe("file c.txt with content_type='model/obj'", 'file="c.txt" content_type="model/obj"')
    probe("missing file", 'file="missing.obj"')
    os.makedirs("md/sub", exist_ok=True); os.makedirs("ad", exist_ok=True)
    shutil.copy("cube.obj", "md/sub/m.obj"); shutil.copy(os.path.join(DATA, "box_rot.obj"), "ad/m.obj")
    probe("meshdir='md', file='sub/m.obj'", 'file="sub/m.obj"', compiler='<compiler meshdir="md"/>')
    probe("assetdir='md', file='sub/m.obj'", 'file="sub/m.obj"', compiler='<compiler assetdir="md"/>')
    probe("assetdir='ad' and meshdir='md/sub', file='m.obj' (meshdir wins)", 'file="m.obj"',
          compiler='<compiler assetdir="ad" meshdir="md/sub"/>')
    probe("absolute file ignores meshdir", f'file="{os.path.abspath("md/sub/m.obj")}"', compiler='<compiler meshdir="nowhere"/>')
    probe("strippath='true', file='a/b/cube.obj'", 'file="a/b/cube.obj"', compiler='<compiler strippath="true"/>')
    # OBJ quirks
    objs = {
        "bad number 'v 1 abc 1' (becomes 0)": CUBE_V.replace("v 1 1 1", "v 1 abc 1") + CUBE_F,
        "missing coordinate 'v 1 1' (becomes 0)": CUBE_V.replace("v 1 1 1", "v 1 1") + CUBE_F,
        "NaN coordinate": CUBE_V.replace("v 1 1 1", "v nan 1 1") + CUBE_F,
        "index 0": CUBE_V + "f 0 4 3 2\n" + CUBE_F[10:],
        "relative index before the first vertex (-9)": CUBE_V + "f 1 4 3 -9\n" + CUBE_F[10:],
        "non-integer index 'x'": CUBE_V + CUBE_F.replace("f 5 6 7 8", "f 5 6 x 8"),
        "out-of-range index 9 in a triangle": CUBE_V + "f 1 4 9\nf 1 3 2\n" + CUBE_F[10:],
        "out-of-range index 9 in a quad (quad dropped)": CUBE_V + "f 1 4 3 9\n" + CUBE_F[10:],
        "face with 2 corners (dropped)": CUBE_V + "f 1 2\n" + CUBE_F,
        "second 'g' group (ignored)": "g a\n" + CUBE_V + CUBE_F[:30] + "g b\n" + CUBE_F[30:],
        "second 'o' object (ignored)": "o a\n" + CUBE_V + CUBE_F[:30] + "o b\n" + CUBE_F[30:],
        "'g' lines before any face": "g a\ng b\n" + CUBE_V + CUBE_F,
        "usemtl / mtllib / s lines": "mtllib x.mtl\n" + CUBE_V + "usemtl a\ns 1\n" + CUBE_F[:30] + "usemtl b\n" + CUBE_F[30:],
        "negative indices": CUBE_V + "f -8 -5 -6 -7\nf -4 -3 -2 -1\n" + CUBE_F[20:],
        "faces before their vertices": "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 4 3 2\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n" + CUBE_F[10:],
        "vn on some faces only": CUBE_V + "vn 0 0 1\nf 1//1 4//1 3//1 2//1\n" + CUBE_F[10:],
        "v with w / colour components": CUBE_V.replace("\n", " 0.5 0.2 0.1\n") + CUBE_F,
        "CRLF line ends": (CUBE_V + CUBE_F).replace("\n", "\r\n"),
    }
    for i, (k, s) in enumerate(objs.items()):
        w(f"q{i}.obj", s)
        probe(f"OBJ: {k}", f'file="q{i}.obj"')
    # inline
    iv = "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1"
    ifc = "0 3 2 0 2 1 4 5 6 4 6 7 0 1 5 0 5 4 1 2 6 1 6 5 2 3 7 2 7 6 3 0 4 3 4 7"
    probe("inline vertex+face", f'vertex="{iv}" face="{ifc}"')
    probe("inline vertex + file", f'file="cube.obj" vertex="{iv}"')
    probe("inline face index 8 of 8 vertices", f'vertex="{iv}" face="0 3 8"')
    probe("inline vertex count not a multiple of 3", f'vertex="{iv[:-2]}" face="{ifc}"')
    probe("inline bad number", f'vertex="{iv[:-1]}x" face="{ifc}"')
    # U-shape: tinyobj ear clipping gives up on the concave octagon
    u = os.path.join(DATA, "ushape.obj")
    for mode in ("legacy", "exact", "convex"):
        probe(f"ushape.obj inertia={mode} (true volume 2.0608, x1000 = 2060.8)", f'file="{u}" inertia="{mode}"', 'density="1000"')

if __name__ == "__main__":
    main()
