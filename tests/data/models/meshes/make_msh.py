"""Writes octa.msh (MuJoCo's legacy binary mesh) for overturn's tests: an octahedron,
off-centre and stretched, with no normals or texture coordinates and one with normals,
so that both layouts are read. Run from this folder: python3 make_msh.py"""
import struct

v = [(0.3, 0.1, -0.1), (-0.2, 0.1, -0.1), (0.05, 0.45, -0.1), (0.05, -0.25, -0.1),
     (0.05, 0.1, 0.35), (0.05, 0.1, -0.5)]
f = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]

def write(name, normals):
    with open(name, "wb") as out:
        out.write(struct.pack("<4i", len(v), len(v) if normals else 0, 0, len(f)))
        for p in v:
            out.write(struct.pack("<3f", *p))
        if normals:
            for p in v:
                out.write(struct.pack("<3f", 0.0, 0.0, 1.0))
        for t in f:
            out.write(struct.pack("<3i", *t))

write("octa.msh", False)
write("octa_normals.msh", True)
