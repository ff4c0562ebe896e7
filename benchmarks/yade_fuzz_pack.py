# Yade 2023.02a script: a randomDensePack packing of a cylinder with radius fuzz, written as plain
# "x y z r -1" lines (the line index is Yade's body id).  Issue: poly-disperse accuracy against Yade.
# Run: yade -n -j1 -x benchmarks/yade_fuzz_pack.py fuzz=0.4 seed=1 out=pack.txt [radius=1.25e-3 R=0.025 H=0.1]
from yade import pack
import sys
args = dict(a.split('=') for a in sys.argv[1:] if '=' in a)
fuzz = float(args['fuzz']); seed = int(args['seed']); out = args['out']
radius = float(args.get('radius', 1.25e-3)); R = float(args.get('R', 0.025)); H = float(args.get('H', 0.1))
sp = pack.randomDensePack(pack.inCylinder((0, 0, 0), (0, 0, H), R), radius=radius, rRelFuzz=fuzz,
                          spheresInCell=2000, returnSpherePack=True, seed=seed)
with open(out, 'w') as fh:
    for c, r in sp:
        fh.write('%.17g %.17g %.17g %.17g -1\n' % (c[0], c[1], c[2], r))
import math
vs = sum(4.0 / 3.0 * math.pi * r ** 3 for c, r in sp)
print('PACK', out, 'N', len(sp), 'solid_fraction', vs / (math.pi * R * R * H))
