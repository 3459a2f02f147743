#!/usr/bin/env python3
"""Compare convex/legacy/shell on 40 random point clouds (no faces) with MuJoCo 4.2."""
import mujoco, numpy as np, subprocess, random, math, os, tempfile
os.chdir(tempfile.mkdtemp())
rng=random.Random(11)
def mj(f,mode):
    m=mujoco.MjModel.from_xml_string(f'<mujoco><asset><mesh name="m" file="{f}" inertia="{mode}"/></asset><worldbody><body><freejoint/><geom type="mesh" mesh="m" pos="0.1 0.2 0.3" quat="0.8 0.2 0.3 -0.1"/></body></worldbody></mujoco>')
    R=np.zeros(9); mujoco.mju_quat2Mat(R,m.body_iquat[1]); R=R.reshape(3,3)
    return m.body_mass[1], m.body_ipos[1], R@np.diag(m.body_inertia[1])@R.T
def rs(f,mode):
    out=subprocess.run([os.path.join(os.path.dirname(os.path.abspath(__file__)),"..","target","release","meshwork"),f,"--inertia",mode,"--pos","0.1","0.2","0.3","--quat","0.8","0.2","0.3","-0.1"],capture_output=True,text=True).stdout
    d={l.split(":")[0]:l.split(":",1)[1] for l in out.splitlines()}
    if "error" in d: return d["error"]
    return float(d["mass"]), np.array([float(x) for x in d["ipos"].split()]), np.array([float(x) for x in d["full"].split()]).reshape(3,3)
worst=0
for t in range(40):
    kind=t%4
    pts=[]
    if kind==0:  # sphere, many points
        for i in range(rng.choice([50,300,1000])):
            u=rng.uniform(-1,1); a=rng.uniform(0,2*math.pi); r=math.sqrt(1-u*u)
            pts.append((r*math.cos(a),r*math.sin(a),u))
    elif kind==1: # box interior+surface with duplicates and near duplicates
        for i in range(300):
            p=[rng.uniform(-1,2) for _ in range(3)]
            if rng.random()<0.5: p[rng.randrange(3)]=rng.choice([-1,2])
            pts.append(tuple(p))
        pts+= [pts[i] for i in range(20)]
        pts+= [tuple(x+1e-7 for x in pts[i]) for i in range(20,40)]
    elif kind==2: # cylinder (many coplanar on caps)
        n=rng.choice([12,64,200])
        for i in range(n):
            a=2*math.pi*i/n
            for z in (0,1.5): pts.append((0.5*math.cos(a),0.5*math.sin(a),z))
        for i in range(50): pts.append((rng.uniform(-.3,.3),rng.uniform(-.3,.3),rng.choice([0,1.5])))
    else: # gaussian cloud, far from origin
        for i in range(500):
            pts.append((100+rng.gauss(0,1),-50+rng.gauss(0,0.3),20+rng.gauss(0,2)))
    rng.shuffle(pts)
    fn=f"cloud{t}.obj"
    open(fn,"w").write("".join("v %.7g %.7g %.7g\n"%p for p in pts))
    for mode in ("convex","legacy","shell"):
        a=mj(fn,mode); b=rs(fn,mode)
        if isinstance(b,str): print(fn,mode,"RUST ERR",b); continue
        e=max(abs(a[0]-b[0])/a[0], np.abs(a[1]-b[1]).max()/np.abs(a[1]).max(), np.abs(a[2]-b[2]).max()/np.abs(a[2]).max())
        worst=max(worst,e)
        if e>1e-12: print(fn,mode,len(pts),"DIFF",e)
print("worst",worst)
