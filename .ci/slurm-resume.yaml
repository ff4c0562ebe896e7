# .ci/slurm: the run that is cancelled mid-run and must resume from its checkpoint: the quick profile's box
# with a finer packing, so that the run outlasts its first checkpoint (2 s) by several seconds on an idle
# machine (r 0.5 mm, 1 654 spheres, took 3.0 s and had finished when the cancel came).
base: none                 # the whole configuration, not layered on config/config.yaml
specimen:
  shape: box
  box: [0.01, 0.01, 0.02]  # lx, ly, lz [m]
params:
  max_strain: 0.006        # [-]
seeds: 1
cluster:
  group_short_min: 0       # no group jobs: the test cancels the simulate job itself
packing_table:
  methods: [random]
  radii: [0.35e-3]
  slices: false
studies:
  calibration:
    packing: {method: random, radius: 0.35e-3}   # 5 244 spheres
    seeds: 1
