#!/usr/bin/env python3
"""Compile each test case with the real MuJoCo, record the results in
tests_data/mujoco_4.2.0_expected.txt, and (if target/release/meshwork exists) compare with the
Rust implementation, writing tools/agreement.md.

Run with /tmp/mjvenv/bin/python (mujoco==4.2.0)."""
import os, subprocess, sys
import numpy as np
import mujoco

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, ".."))
DATA = os.path.join(ROOT, "tests_data")
BIN = os.path.join(ROOT, "target", "release", "meshwork")

PLACEMENTS = {
    "P1": ("0.3 -0.2 0.5", "0.9 0.1 -0.3 0.2", "density 7.5"),
    "P0": ("0 0 0", "1 0 0 0", "density 1000"),
    "P2": ("-1 2 0.25", "0.2 -0.7 0.4 0.5", "mass 2.5"),
}
FILES = ["unit_cube.obj", "box_rot.obj", "tetra.obj", "lshape.obj", "bad_winding.obj",
         "octa_binary.stl", "box_solid_header.stl", "cloud_nofaces.obj", "dented_cube.obj",
         "pentaprism.obj", "two_groups.obj", "ushape.obj", "ngon_nonplanar.obj", "star_prism.obj"]
REFUSALS = [("flat_square.obj", "legacy"), ("flat_square.obj", "exact"), ("reversed_cube.obj", "exact"),
            ("zero_index.obj", "legacy"), ("triangle_only.obj", "legacy"), ("truncated.stl", "legacy"),
            ("octa_ascii.stl", "legacy")]
MODES = ["legacy", "convex", "exact", "shell"]
INLINE_TET = ("0 0 0 1.5 0 0 0 0.8 0 0.1 0.2 1.1", "0 2 1 0 1 3 0 3 2 1 2 3")

def cases():
    for f in FILES:
        for mode in MODES:
            for pk in (["P1", "P0", "P2"] if mode == "legacy" else ["P1", "P2"]):
                yield (f"{f}:{mode}:{pk}", f, mode, "1 1 1", pk, None)
    for f, mode in REFUSALS:
        if f != "octa_ascii.stl":
            yield (f"{f}:{mode}:P1", f, mode, "1 1 1", "P1", None)
    yield ("reversed_cube.obj:legacy:P1", "reversed_cube.obj", "legacy", "1 1 1", "P1", None)
    for mode in MODES:
        yield (f"box_rot.obj:{mode}:P2:refpos+refquat", "box_rot.obj", mode,
               "1 1 1 0.1 0.2 0.3 0.9 0.3 0.1 0.2", "P2", None)
        yield (f"box_rot.obj:{mode}:P1:scale", "box_rot.obj", mode, "2 3 0.5", "P1", None)
        yield (f"lshape.obj:{mode}:P2:negscale", "lshape.obj", mode, "-1 0.5 2", "P2", None)
        yield (f"octa_ascii.stl:{mode}:P1 (vs MuJoCo on octa_binary.stl)", "octa_ascii.stl", mode,
               "1 1 1", "P1", "octa_binary.stl")
        yield (f"inline_tetra:{mode}:P1", "inline:%s;%s" % INLINE_TET, mode, "1 1 1", "P1", None)

def split_scale(scale):
    v = scale.split()
    ref = ""
    if len(v) > 3:
        ref = f'refpos="{" ".join(v[3:6])}" refquat="{" ".join(v[6:10])}"'
    return " ".join(v[:3]), ref

def mujoco_result(file, mode, scale, pk):
    pos, quat, mass = PLACEMENTS[pk]
    scale, ref = split_scale(scale)
    kind, val = mass.split()
    if file.startswith("inline:"):
        v, f = file[len("inline:"):].split(";")
        asset = f'vertex="{v}" face="{f}"'
    else:
        asset = f'file="{os.path.join(DATA, file)}"'
    xml = (f'<mujoco><asset><mesh name="m" {asset} inertia="{mode}" scale="{scale}" {ref}/></asset>'
           f'<worldbody><body><freejoint/><geom type="mesh" mesh="m" pos="{pos}" quat="{quat}" '
           f'{kind}="{val}"/></body></worldbody></mujoco>')
    try:
        m = mujoco.MjModel.from_xml_string(xml)
    except Exception as e:
        msg = str(e).split("\n")[0].replace("Error: ", "", 1)
        return None, msg
    q = m.body_iquat[1].copy()
    R = np.zeros(9); mujoco.mju_quat2Mat(R, q); R = R.reshape(3, 3)
    full = R @ np.diag(m.body_inertia[1]) @ R.T
    vals = [m.body_mass[1], *m.body_ipos[1], *q, *m.body_inertia[1], *full.ravel()]
    return vals, None

def rust_result(file, mode, scale, pk):
    pos, quat, mass = PLACEMENTS[pk]
    v = scale.split()
    extra = ["--refpos", *v[3:6], "--refquat", *v[6:10]] if len(v) > 3 else []
    scale = " ".join(v[:3])
    kind, val = mass.split()
    path = file if file.startswith("inline:") else os.path.join(DATA, file)
    args = [BIN, path, "--inertia", mode, "--scale", *scale.split(), "--pos", *pos.split(),
            "--quat", *quat.split(), f"--{kind}", val, *extra]
    out = subprocess.run(args, capture_output=True, text=True).stdout
    res = {}
    for line in out.splitlines():
        k, v = line.split(":", 1)
        res[k] = v.strip() if k == "error" else [float(x) for x in v.split()]
    return res

def main():
    rows = []
    lines = ["# MuJoCo 4.2.0 results, recorded by tools/mj_record.py",
             "# name | file | inertia | scale [refpos refquat] | pos | quat | density/mass | "
             "mass ipos(3) iquat(4) inertia(3) full(9)  or  ERR message"]
    for name, file, mode, scale, pk, mjfile in cases():
        vals, err = mujoco_result(mjfile or file, mode, scale, pk)
        pos, quat, mass = PLACEMENTS[pk]
        res = "ERR " + err if err else " ".join(repr(float(x)) for x in vals)
        lines.append(" | ".join([name, file, mode, scale, pos, quat, mass, res]))
        rows.append((name, file, mode, scale, pk, vals, err))
    with open(os.path.join(DATA, "mujoco_4.2.0_expected.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("recorded", len(rows), "cases")
    if not os.path.exists(BIN):
        return
    md = ["| case | MuJoCo body_mass | MuJoCo body_ipos | MuJoCo body_inertia | "
          "rel. diff mass | rel. diff ipos | rel. diff full tensor | exact tensor vs MuJoCo |",
          "|---|---|---|---|---|---|---|---|"]
    worst = 0.0
    for name, file, mode, scale, pk, vals, err in rows:
        r = rust_result(file, mode, scale, pk)
        if err:
            md.append(f"| {name} | refused: `{err}` | | | ours: `{r.get('error', 'COMPUTED!')}` | | | |")
            continue
        if "error" in r:
            md.append(f"| {name} | {vals[0]!r} | | | ours failed: {r['error']} | | | |")
            worst = float("inf"); continue
        M = vals[0]; ip = np.array(vals[1:4]); inert = vals[8:11]; full = np.array(vals[11:20])
        dm = abs(r["mass"][0] - M) / abs(M)
        dp = np.abs(np.array(r["ipos"]) - ip).max() / max(np.abs(ip).max(), 1e-300)
        di = np.abs(np.array(r["full"]) - full).max() / np.abs(full).max()
        de = np.abs(np.array(r["exact_full"]) - full).max() / np.abs(full).max()
        worst = max(worst, dm, dp, di)
        fmt = lambda a: "[" + ", ".join("%.15g" % x for x in a) + "]"
        md.append(f"| {name} | {M:.15g} | {fmt(ip)} | {fmt(inert)} | {dm:.1e} | {dp:.1e} | "
                  f"{di:.1e} | {de:.1e} |")
    md.append("")
    md.append(f"worst relative difference (mass, ipos, full tensor): {worst:.3e}")
    md.append("")
    md.append("MuJoCo on the ASCII STL itself: `%s`" % mujoco_result("octa_ascii.stl", "legacy", "1 1 1", "P1")[1])
    with open(os.path.join(HERE, "agreement.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print("worst", worst)

if __name__ == "__main__":
    main()
