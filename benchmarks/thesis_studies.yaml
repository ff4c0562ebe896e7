# Timing config of the thesis studies: config/config.yaml with only the thesis chapter-5 studies (calibration, size, gamma,
# cohesion, packing, fuzz), their 18 packings, no stability study and no Table 4.2 extra packings:
#   snakemake -j2 --configfile benchmarks/thesis_studies.yaml   (docs/performance.md, "Thesis studies")
base: none               # the whole configuration, not layered on config/config.yaml (docs/studies.md)
specimen:
  shape: cylinder
  diameter: 0.05
  height: 0.1
params:
  young: 17000000000.0
  poisson: 0.15
  density: 2400.0
  tensile_strength: 3163000.0
  cohesion: 9000000.0
  friction_deg: 34.25
  residual_friction_deg: null
  softening: 1.0
  gamma: 1.45
  damping: 0.4
  dt_safety: 0.8
  strain_rate: null
  stop_fraction: 0.5
  max_strain: 0.01
  max_steps: 2000000
  record_every: 100
  verlet_margin: 0.2
  yade_compat: false
  threads: 0
seeds: 3
vtk_every: 0
calibrate:
  packing:
    method: random
    radius: 0.00125
    fuzz: 0.0
  seeds: 3
  params:
    record_every: 20
  free:
    cohesion:
    - 1000000.0
    - 40000000.0
    tensile_strength:
    - 300000.0
    - 15000000.0
    young:
    - 2000000000.0
    - 80000000000.0
  targets:
    ucs: 13720600.0
    strain_at_peak: 0.00197
  tolerance:
    ucs: 0.005
    strain_at_peak: 0.025
  max_evaluations: 10
  alternatives:
    gamma~1.4:
      gamma: 1.4
    cohesion~6e+06:
      cohesion: 6000000.0
  multi_test:
    targets:
      uts: 1719400.0
    tolerance:
      uts: 0.02
  transfer:
    radius: 0.001
    seeds: 2
sensitivity:
  in_all: false
  packing:
    method: random
    radius: 0.00125
    fuzz: 0.0
  seeds: 1
  trajectories: 10
  levels: 4
  design_seed: 1
  scenes:
  - uniaxial
  - tension
  num_resamples: 1000
  ranges:
    young:
    - 10000000000.0
    - 24000000000.0
    poisson:
    - 0.05
    - 0.3
    tensile_strength:
    - 2000000.0
    - 4500000.0
    cohesion:
    - 6000000.0
    - 12000000.0
    friction_deg:
    - 25.0
    - 45.0
    gamma:
    - 1.3
    - 1.6
packing_table:
  methods:
  - random
  - hexagonal
  radii: []
  seeds: 1
  slices: true
studies:
  calibration:
    description: calibration case against Pando and Flores
    packing:
      method: random
      radius: 0.00125
      fuzz: 0.0
    seeds: 3
  size:
    description: effect of particle size
    packing:
      method: random
      radius: 0.00125
      fuzz: 0.0
    vary:
      radius:
      - 0.0005
      - 0.00075
      - 0.001
      - 0.00125
    seeds: 1
  gamma:
    description: influence of the interaction range
    packing:
      method: random
      radius: 0.00125
      fuzz: 0.0
    vary:
      gamma:
      - 1.2
      - 1.3
      - 1.4
      - 1.45
      - 1.5
    seeds: 3
  cohesion:
    description: influence of cohesion
    packing:
      method: random
      radius: 0.00125
      fuzz: 0.0
    vary:
      cohesion:
      - 5000000.0
      - 7000000.0
      - 9000000.0
      - 11000000.0
      - 13000000.0
    seeds: 3
  packing:
    description: random against hexagonal packing
    packing:
      method: random
      radius: 0.00125
      fuzz: 0.0
    vary:
      method:
      - random
      - hexagonal
      radius:
      - 0.00075
      - 0.001
      - 0.00125
    seeds: 1
  fuzz:
    description: poly-disperse packings (fuzz)
    packing:
      method: random
      radius: 0.00125
      fuzz: 0.0
    vary:
      fuzz:
      - 0.0
      - 0.2
      - 0.4
      - 0.6
    seeds: 3
stability:
  enabled: false
  packing:
    method: random
    radius: 0.00125
    fuzz: 0.0
  seed: 1
  knobs:
    dt_safety:
    - 0.1
    - 0.2
    - 0.4
    - 0.6
    - 0.8
    - 1.0
    - 1.2
    strain_rate:
    - 0.05
    - 0.1
    - 0.2
    - 0.5
    - 1.0
    - 2.0
    - 5.0
    - 10.0
    damping:
    - 0.0
    - 0.1
    - 0.2
    - 0.4
    - 0.6
    - 0.8
    verlet_margin:
    - 0.02
    - 0.05
    - 0.1
    - 0.2
    - 0.3
    - 0.5
  size_study: size
  seed_study: calibration
  tolerances_pct:
  - 1.0
  - 2.0
  map:
    max_strain: 0.001
    dt_safety:
    - 0.6
    - 0.8
    - 1.0
    - 1.2
    - 1.4
    - 1.6
    - 1.8
    - 2.0
    gamma:
    - 1.2
    - 1.3
    - 1.4
    - 1.45
    - 1.5
    fuzz:
    - 0.0
    - 0.2
    - 0.4
    - 0.6
    method:
    - random
    - hexagonal
  seed_check:
    seeds:
    - 2
    - 3
    dt_safety:
    - 1.0
    - 1.2
    strain_rate:
    - 0.1
    - 0.2
    - 1.0
