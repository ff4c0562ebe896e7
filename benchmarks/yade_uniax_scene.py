# Copied from ../shared/reference/yade/yade_uniax.py (the scene of the stored Yade reference runs) for
# benchmarks/yade_side_by_side.py; changes: density is a key (rho=, default 2400 as there), and steps=S1,S2 times
# S1 steps then S2 - S1 more and exits (the steady-state rate of benchmarks/steady_state.py); recper=N samples the
# history every N steps (default 100, as there).
# Yade 2023.02a reference run of the thesis uniaxial scene (JCFPM). Run: yade -n -j1 -x uniax_jcfpm3.py key=value ...
from yade import pack
import time, sys, json, math
args = dict(a.split('=') for a in sys.argv[1:] if '=' in a)
gamma = float(args.get('gamma', 1.45)); coh = float(args.get('coh', 9e6)); ts = float(args.get('ts', 3.163e6))
dtsafety = float(args.get('dts', 0.8)); rate = float(args.get('rate', 0.5)); damp = float(args.get('damp', 0.4))
packf = args['pack']; out = args.get('out', 'ref.json'); maxeps = float(args.get('maxeps', 0.006))
mat = O.materials.append(JCFpmMat(type=1, young=float(args.get('young', 17e9)), poisson=float(args.get('nu', 0.15)),
                                  density=float(args.get('rho', 2400)), tensileStrength=ts, cohesion=coh, frictionAngle=math.radians(float(args.get('phi', 34.25)))))
sp = pack.SpherePack(); sp.load(packf); sp.toSimulation(material=mat)
bb = uniaxialTestFeatures(); negIds, posIds, axis, area = bb['negIds'], bb['posIds'], bb['axis'], bb['area']
rmin = min(b.shape.radius for b in O.bodies)
O.engines = [
  ForceResetter(),
  InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=gamma, label='is2aabb')], verletDist=.05*rmin),
  InteractionLoop([Ig2_Sphere_Sphere_ScGeom(interactionDetectionFactor=gamma, label='ss2sc')],
                  [Ip2_JCFpmMat_JCFpmMat_JCFpmPhys(cohesiveTresholdIteration=1)],
                  [Law2_ScGeom_JCFpmPhys_JointedCohesiveFrictionalPM(recordCracks=False, label='law')]),
  NewtonIntegrator(damping=damp),
  UniaxialStrainer(strainRate=-rate, axis=axis, asymmetry=0, posIds=posIds, negIds=negIds,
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
nb = sum(1 for i in O.interactions if i.isReal)
L0 = O.bodies[posIds[0]].state.pos[axis] - O.bodies[negIds[0]].state.pos[axis]
ss2sc.interactionDetectionFactor = 1.; is2aabb.aabbEnlargeFactor = 1.
t0 = time.time(); it0 = O.iter
if 'steps' in args:  # steady-state timing (benchmarks/steady_state.py): S1 steps, then S2 - S1 more, each timed
    s1, s2 = (int(x) for x in args['steps'].split(','))
    O.run(s1, True); t1 = time.time() - t0
    t2s = time.time(); O.run(s2 - s1, True); t2 = time.time() - t2s
    json.dump(dict(yade_version='2023.02a', N=len(O.bodies), bonds_initial=nb, steps=[s1, s2], wall_first_s=t1,
                   wall_rest_s=t2, steady_particle_steps_per_s=len(O.bodies) * (s2 - s1) / t2), open(out, 'w'))
    sys.exit(0)
O.run(10**9, True)
wall = time.time()-t0; steps = O.iter-it0
k = max(range(len(data['stress'])), key=lambda i: data['stress'][i])
res = dict(yade_version='2023.02a', N=len(O.bodies), bonds_initial=nb, dt=O.dt, steps=steps, wall_s=wall,
           particle_steps_per_s=len(O.bodies)*steps/wall, ucs_Pa=data['stress'][k], strain_at_peak=data['strain'][k],
           area_m2=area, L0_m=L0, neg_ids=list(negIds), pos_ids=list(posIds),
           params=dict(gamma=gamma, cohesion=coh, tensile_strength=ts, young=float(args.get('young', 17e9)),
                       poisson=float(args.get('nu', 0.15)), density=float(args.get('rho', 2400)), friction_deg=float(args.get('phi', 34.25)),
                       damping=damp, dt_safety=dtsafety, strain_rate=rate, packing=packf.split('/')[-1]),
           history=data)
json.dump(res, open(out, 'w'))
print("RESULT", {k: v for k, v in res.items() if k not in ('history', 'neg_ids', 'pos_ids')})
