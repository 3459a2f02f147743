#!/usr/bin/env python3
"""Write the test meshes in tests_data/ (deterministic)."""
import math, os, random, struct
import numpy as np

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests_data")
os.makedirs(OUT, exist_ok=True)

def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]

def w(name, text):
    with open(os.path.join(OUT, name), "w", newline="\n") as f:
        f.write(text)

# 1. unit cube, quads
CUBE_V = [(0,0,0),(1,0,0),(1,1,0),(0,1,0),(0,0,1),(1,0,1),(1,1,1),(0,1,1)]
CUBE_Q = [(1,4,3,2),(5,6,7,8),(1,2,6,5),(2,3,7,6),(3,4,8,7),(4,1,5,8)]
w("unit_cube.obj", "# unit cube [0,1]^3, quad faces\n" +
  "".join("v %g %g %g\n" % v for v in CUBE_V) + "".join("f %d %d %d %d\n" % q for q in CUBE_Q))

# 2. 1 x 2 x 3 box, rotated and off-centre; quads with v/vt/vn corners and extra OBJ lines
R = np.array([[0.36,0.48,-0.8],[-0.8,0.6,0],[0.48,0.64,0.6]])
c = np.array([1.25,-0.5,2.0])
V = []
for x in (-0.5,0.5):
    for y in (-1.0,1.0):
        for z in (-1.5,1.5):
            V.append(c + R @ np.array([x,y,z]))
def idx(ix,iy,iz): return 4*ix+2*iy+iz+1
BQ = [(idx(0,0,0),idx(0,0,1),idx(0,1,1),idx(0,1,0)),(idx(1,0,0),idx(1,1,0),idx(1,1,1),idx(1,0,1)),
      (idx(0,0,0),idx(1,0,0),idx(1,0,1),idx(0,0,1)),(idx(0,1,0),idx(0,1,1),idx(1,1,1),idx(1,1,0)),
      (idx(0,0,0),idx(0,1,0),idx(1,1,0),idx(1,0,0)),(idx(0,0,1),idx(1,0,1),idx(1,1,1),idx(0,1,1))]
s = "# 1 x 2 x 3 box rotated by R and centred at (1.25,-0.5,2)\nmtllib box.mtl\no box\n"
s += "".join("v %.6f %.6f %.6f\n" % tuple(v) for v in V)
s += "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
normals = [-R[:,0], R[:,0], -R[:,1], R[:,1], -R[:,2], R[:,2]]
s += "".join("vn %.6f %.6f %.6f\n" % tuple(n) for n in normals)
s += "usemtl grey\ns off\n"
for k, q in enumerate(BQ):
    s += "f " + " ".join("%d/%d/%d" % (q[j], j+1, k+1) for j in range(4)) + "\n"
w("box_rot.obj", s)

# 3. irregular tetrahedron, negative (relative) indices
T = [(0.1,0.2,0.3),(2.3,0.1,-0.4),(0.7,1.9,0.2),(0.4,0.6,1.7)]
def orient(a,b,c,d):  # make (a,b,c) counter-clockwise seen from outside (d inside)
    A,B,C,D = (np.array(T[i]) for i in (a,b,c,d))
    return (a,b,c) if np.dot(np.cross(B-A,C-A), D-A) < 0 else (a,c,b)
tris = [orient(0,1,2,3), orient(0,1,3,2), orient(0,2,3,1), orient(1,2,3,0)]
s = "# irregular tetrahedron; faces use negative (relative) indices\n"
s += "".join("v %g %g %g\n" % v for v in T)
s += "".join("f %d %d %d\n" % tuple(i-4 for i in t) for t in tris)
w("tetra.obj", s)

# 4. L-shaped prism: concave hexagon caps (n-gon), quad sides, off-origin decimals
L2 = [(0,0),(2,0),(2,1),(1,1),(1,2),(0,2)]
ox, oy, oz, h = 0.3, -0.7, 0.15, 0.8
LV = [(x*0.9+ox, y*0.9+oy, oz) for x,y in L2] + [(x*0.9+ox, y*0.9+oy, oz+h) for x,y in L2]
s = "# L-shaped prism (non-convex): hexagonal caps, quad sides\n"
s += "".join("v %.4f %.4f %.4f\n" % v for v in LV)
s += "f 6 5 4 3 2 1\nf 7 8 9 10 11 12\n"
s += "".join("f %d %d %d %d\n" % (k+1, (k+1)%6+1, (k+1)%6+7, k+7) for k in range(6))
w("lshape.obj", s)

# 5. box with one face wound the wrong way (inconsistent orientation)
BV = [(x*1.5-0.2, y*0.5+0.1, z*0.75+0.3) for x,y,z in CUBE_V]
s = "# 1.5 x 0.5 x 0.75 box, top face (5 6 7 8) reversed\n"
s += "".join("v %g %g %g\n" % v for v in BV)
q2 = list(CUBE_Q); q2[1] = (8,7,6,5)
s += "".join("f %d %d %d %d\n" % q for q in q2)
w("bad_winding.obj", s)

# 6. irregular octahedron as ASCII and binary STL (same float32 coordinates)
OV = [(1.3,0.1,-0.2),(-0.9,0.2,0.1),(0.2,1.1,0.3),(0.1,-1.4,-0.1),(0.05,0.15,1.2),(-0.1,0.05,-0.8)]
OV = [tuple(f32(x) for x in v) for v in OV]
OF = []
for a in (0,1):
    for b in (2,3):
        for cc in (4,5):
            A,B,C = (np.array(OV[i]) for i in (a,b,cc))
            cen = sum(np.array(v) for v in OV)/6
            n = np.cross(B-A,C-A)
            OF.append((a,b,cc) if np.dot(n, A-cen) > 0 else (a,cc,b))
def stl_ascii(name, V, F, title):
    s = "solid %s\n" % title
    for f in F:
        A,B,C = (np.array(V[i]) for i in f)
        n = np.cross(B-A,C-A); n = n/np.linalg.norm(n)
        s += "  facet normal %.6e %.6e %.6e\n    outer loop\n" % tuple(n)
        for i in f:
            s += "      vertex %.9g %.9g %.9g\n" % V[i]
        s += "    endloop\n  endfacet\n"
    s += "endsolid %s\n" % title
    w(name, s)
def stl_binary(name, V, F, header):
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(header.ljust(80, b"\0")[:80]); f.write(struct.pack("<I", len(F)))
        for tri in F:
            f.write(struct.pack("<3f", 0, 0, 0))
            for i in tri: f.write(struct.pack("<3f", *V[i]))
            f.write(b"\0\0")
stl_ascii("octa_ascii.stl", OV, OF, "octa")
stl_binary("octa_binary.stl", OV, OF, b"binary STL of the irregular octahedron")

# 7. binary STL whose header starts with 'solid' (MuJoCo reads it as binary)
BTRI = []
for q in CUBE_Q:
    a,b,cc,d = (i-1 for i in q)
    BTRI += [(a,b,cc),(a,cc,d)]
BV2 = [tuple(f32(x) for x in (vx*0.6+0.25, vy*1.1-0.35, vz*0.45+0.05)) for vx,vy,vz in CUBE_V]
stl_binary("box_solid_header.stl", BV2, BTRI, b"solid box (binary despite the header)")

# 8. point cloud without faces (MuJoCo uses the convex hull as faces)
rng = random.Random(2024)
s = "# 80 points on an ellipsoid, no faces\n"
for _ in range(80):
    u = rng.uniform(-1,1); t = rng.uniform(0, 2*math.pi); r = math.sqrt(1-u*u)
    s += "v %.6f %.6f %.6f\n" % (0.9*r*math.cos(t)+0.2, 0.5*r*math.sin(t)-0.1, 0.3*u+0.4)
w("cloud_nofaces.obj", s)

# 9. cube with a dent: top is 4 triangles to a centre vertex pushed inside (non-convex)
DV = CUBE_V + [(0.5,0.5,0.6)]
s = "# unit cube with a dented top (apex at z=0.6, inside the hull)\n"
s += "".join("v %g %g %g\n" % v for v in DV)
s += "f 1 4 3 2\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"
s += "f 5 6 9\nf 6 7 9\nf 7 8 9\nf 8 5 9\n"
w("dented_cube.obj", s)

# 10. pentagonal prism with pentagon faces (convex n-gon)
pv = [(math.cos(2*math.pi*k/5+0.3)*0.7, math.sin(2*math.pi*k/5+0.3)*0.7) for k in range(5)]
s = "# pentagonal prism, pentagon caps\n"
s += "".join("v %.6f %.6f -0.25\n" % p for p in pv) + "".join("v %.6f %.6f 0.55\n" % p for p in pv)
s += "f 5 4 3 2 1\nf 6 7 8 9 10\n" + "".join("f %d %d %d %d\n" % (k+1,(k+1)%5+1,(k+1)%5+6,k+6) for k in range(5))
w("pentaprism.obj", s)

# 11. an OBJ whose second group MuJoCo ignores
s = "# two groups: MuJoCo keeps only the faces of the first one\n"
s += "".join("v %g %g %g\n" % v for v in CUBE_V) + "v 3 0 0\nv 4 0 0\nv 3 1 0\nv 3 0 1\n"
s += "g first\n" + "".join("f %d %d %d %d\n" % q for q in CUBE_Q)
s += "g second\nf 9 11 10\nf 9 10 12\nf 9 12 11\nf 10 11 12\n"
w("two_groups.obj", s)
print("wrote", sorted(os.listdir(OUT)))

# 12. U-shaped prism (not star-shaped about its centre of mass: legacy over-counts)
U2 = [(0,0),(3,0),(3,2),(2,2),(2,0.6),(1,0.6),(1,2),(0,2)]
ox, oy, oz, h = -0.4, 0.2, 0.1, 0.7
UV = [(x*0.8+ox, y*0.8+oy, oz) for x,y in U2] + [(x*0.8+ox, y*0.8+oy, oz+h) for x,y in U2]
s = "# U-shaped prism (non-convex, not star-shaped): octagonal caps, quad sides\n"
s += "".join("v %.4f %.4f %.4f\n" % v for v in UV)
s += "f 8 7 6 5 4 3 2 1\nf 9 10 11 12 13 14 15 16\n"
s += "".join("f %d %d %d %d\n" % (k+1, (k+1)%8+1, (k+1)%8+9, k+9) for k in range(8))
w("ushape.obj", s)

# 13. prisms whose caps are a non-planar heptagon and a concave 10-pointed star (n-gons that
# only match MuJoCo if the ear clipping is tinyobjloader's)
def prism(name, pv, zt, title):
    n = len(pv)
    s = "# %s\n" % title
    s += "".join("v %.6f %.6f 0\n" % p for p in pv)
    s += "".join("v %.6f %.6f %.6f\n" % (p[0], p[1], zt[k]) for k, p in enumerate(pv))
    s += "f " + " ".join(str(k) for k in range(n, 0, -1)) + "\n"
    s += "f " + " ".join(str(n + 1 + k) for k in range(n)) + "\n"
    s += "".join("f %d %d %d %d\n" % (k+1, (k+1)%n+1, (k+1)%n+1+n, k+1+n) for k in range(n))
    w(name, s)
prism("ngon_nonplanar.obj", [(math.cos(2*math.pi*k/7), math.sin(2*math.pi*k/7)) for k in range(7)],
      [1.0 + 0.3*math.sin(3*k+1) for k in range(7)], "heptagonal prism with a non-planar top heptagon")
prism("star_prism.obj", [((1.0 if k % 2 == 0 else 0.45)*math.cos(2*math.pi*k/10),
                          (1.0 if k % 2 == 0 else 0.45)*math.sin(2*math.pi*k/10)) for k in range(10)],
      [0.8]*10, "prism over a concave 10-gon (five-pointed star)")

# refusals
w("flat_square.obj", "# a flat square (zero volume), both sides\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf 1 4 3 2\n")
w("reversed_cube.obj", "# unit cube with every face wound inward\n" +
  "".join("v %g %g %g\n" % v for v in CUBE_V) + "".join("f %d %d %d %d\n" % tuple(reversed(q)) for q in CUBE_Q))
w("zero_index.obj", "# face index 0 does not exist in OBJ\n" +
  "".join("v %g %g %g\n" % v for v in CUBE_V) + "f 0 4 3 2\n" + "".join("f %d %d %d %d\n" % q for q in CUBE_Q[1:]))
w("triangle_only.obj", "# three vertices\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
with open(os.path.join(OUT, "octa_binary.stl"), "rb") as f:
    b = f.read()
with open(os.path.join(OUT, "truncated.stl"), "wb") as f:
    f.write(b[:-30])
print("wrote", sorted(os.listdir(OUT)))
