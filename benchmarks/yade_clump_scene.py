# Yade 2023.02a: the thesis uniaxial scene (JCFPM) of benchmarks/yade_uniax_scene.py on a packing of clumps, for
# benchmarks/yade_clumps.py.  The packing is a Yade text file with a fifth column, each sphere's clump (jcfpm pack
# --clump T --export-yade F); every clump is made with O.bodies.appendClumped(members, discretization=N), so Yade
# integrates its mass and inertia on the grid jcfpm uses.  The loaded layers are the clumps with a member within
# 2.2 R of an end (negPosExtremeIds on the members, taken to their clumps), driven by UniaxialStrainer through
# their clump bodies; the stress area is given (area=, the one jcfpm reports), the strain is the strainer's (the
# first layer clumps' centres).  Run: yade -n -j1 -x yade_clump_scene.py pack=F area=A disc=N out=J key=value ...
from yade import pack
import time, sys, json, math
args = dict(a.split('=') for a in sys.argv[1:] if '=' in a)
gamma = float(args.get('gamma', 1.45)); coh = float(args.get('coh', 9e6)); ts = float(args.get('ts', 3.163e6))
dtsafety = float(args.get('dts', 0.8)); rate = float(args.get('rate', 0.5)); damp = float(args.get('damp', 0.4))
packf = args['pack']; out = args.get('out', 'ref.json'); maxeps = float(args.get('maxeps', 0.006))
area = float(args['area']); disc = int(args.get('disc', 15))
mat = O.materials.append(JCFpmMat(type=1, young=float(args.get('young', 17e9)), poisson=float(args.get('nu', 0.15)),
                                  density=float(args.get('rho', 2400)), tensileStrength=ts, cohesion=coh,
                                  frictionAngle=math.radians(float(args.get('phi', 34.25)))))
members = {}
order = []
for line in open(packf):
    p = line.split()
    if not p:
        continue
    x, y, z, r, c = float(p[0]), float(p[1]), float(p[2]), float(p[3]), int(p[4])
    members.setdefault(c, []).append(((x, y, z), r))
    order.append(c)
clump_of = {}  # member body id -> clump body id
for c in sorted(members):
    if c < 0:
        for (pos, r) in members[c]:
            O.bodies.append(sphere(pos, r, material=mat))
        continue
    cid, mids = O.bodies.appendClumped([sphere(pos, r, material=mat) for pos, r in members[c]], discretization=disc)
    for m in mids:
        clump_of[m] = cid
spheres = [b for b in O.bodies if isinstance(b.shape, Sphere)]
zs = [b.state.pos[2] for b in spheres]
rmax = max(b.shape.radius for b in spheres)
zlo = min(b.state.pos[2] - b.shape.radius for b in spheres); zhi = max(b.state.pos[2] + b.shape.radius for b in spheres)
def layer(pred):
    ids = []
    for b in spheres:
        if pred(b):
            i = clump_of.get(b.id, b.id)
            if i not in ids:
                ids.append(i)
    return ids
negIds = layer(lambda b: b.state.pos[2] - 2.2 * b.shape.radius <= zlo)
posIds = layer(lambda b: b.state.pos[2] + 2.2 * b.shape.radius >= zhi)
rmin = min(b.shape.radius for b in spheres)
O.engines = [
  ForceResetter(),
  InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=gamma, label='is2aabb')], verletDist=.05*rmin),
  InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=gamma, label='ss2sc')],
                  [Ip2_JCFpmMat_JCFpmMat_JCFpmPhys(cohesiveTresholdIteration=1)],
                  [Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM(recordCracks=False, label='law')]),
  NewtonIntegrator(damping=damp),
  UniaxialStrainer(strainRate=-rate, axis=2, asymmetry=0, posIds=posIds, negIds=negIds,
                   crossSectionArea=area, blockDisplacements=False, blockRotations=False, setSpeeds=True, label='strainer'),
  PyRunner(iterPeriod=int(args.get('recper', 100)), command='rec()'),
]
O.dt = dtsafety*PWaveTimeStep()
data = dict(iter=[], strain=[], stress=[], tensile_cracks=[], shear_cracks=[])
def rec():
    for k, v in (('iter', O.iter), ('strain', -strainer.strain), ('stress', -strainer.avgStress),
                 ('tensile_cracks', law.nbTensCracks), ('shear_cracks', law.nbShearCracks)):
        data[k].append(v)
    s = data['stress']
    if len(s) > 20 and max(s) > 0 and s[-1] < 0.5*max(s): O.pause()
    if -strainer.strain > maxeps: O.pause()
    if O.iter % 2000 == 0: print('it', O.iter, 'eps', -strainer.strain, 'sig', -strainer.avgStress, flush=True)
O.step()
L0 = O.bodies[posIds[0]].state.pos[2] - O.bodies[negIds[0]].state.pos[2]
nb = sum(1 for i in O.interactions if i.isReal)
ss2sc.interactionDetectionFactor = 1.; is2aabb.aabbEnlargeFactor = 1.
t0 = time.time(); it0 = O.iter
O.run(10**9, True)
wall = time.time()-t0; steps = O.iter-it0
k = max(range(len(data['stress'])), key=lambda i: data['stress'][i])
clumps = [b for b in O.bodies if b.isClump]
res = dict(yade_version='2023.02a', N=len(spheres), n_clumps=len(clumps), bonds_initial=nb, dt=O.dt, steps=steps,
           wall_s=wall, ucs_Pa=data['stress'][k], strain_at_peak=data['strain'][k], area_m2=area,
           n_neg=len(negIds), n_pos=len(posIds), L0_m=L0,
           clump_mass_kg=sum(b.state.mass for b in clumps), clump_inertia_sum=sum(sum(b.state.inertia) for b in clumps),
           params=dict(gamma=gamma, cohesion=coh, tensile_strength=ts, young=float(args.get('young', 17e9)),
                       poisson=float(args.get('nu', 0.15)), density=float(args.get('rho', 2400)),
                       friction_deg=float(args.get('phi', 34.25)), damping=damp, dt_safety=dtsafety, strain_rate=rate,
                       discretization=disc, packing=packf.split('/')[-1]),
           history=data)
json.dump(res, open(out, 'w'))
print("RESULT", {k: v for k, v in res.items() if k != 'history'})
