# jcfpm quick profile: every study on a small box specimen with few variants (a few minutes).
# The test suite runs it end to end. Keys as in config/config.yaml (schema: workflow/schemas/config.schema.yaml).
base: none                 # the whole configuration: not layered on config/config.yaml (whose studies it would keep)
specimen:
  shape: box               # small box specimen
  box: [0.01, 0.01, 0.02]  # lx, ly, lz [m]
params:                    # thesis parameters (defaults of jcfpm simulate) except:
  max_strain: 0.006        # stop at this strain [-] if the stress has not dropped yet
seeds: 1                   # seeds per variant
calibrate:                 # `snakemake -j2 calibrate`: the automatic calibration on the small box
  packing: {method: random, radius: 1.0e-3}   # the calibrated model
  seeds: 2                 # packings averaged per evaluation
  params: {record_every: 20}   # finer sampling of the peak
  targets: {ucs: 5.0e+6, young_modulus: 4.0e+9}   # UCS [Pa], secant slope [Pa] (the box's peak strain is too rough a target)
  tolerance: {ucs: 0.02, young_modulus: 0.02}      # relative
  max_evaluations: 6       # evaluations at most per case
  alternatives:            # the same targets from another start
    cohesion~6e+06: {cohesion: 6.0e+6}   # start c [Pa]
  transfer:                # the finer model calibrated to the main case's mean curve
    radius: 0.8e-3         # [m]
    seeds: 1               # packings
infer:                     # `snakemake -j2 infer`: the posterior of four free parameters on the small box (jcfpm.studies.infer; not part of `all`)
  packing: {method: random, radius: 1.0e-3}   # the calibration case's packing of this profile
  seeds: 2                 # packings per sample: their scatter is the likelihood's seed noise
  params: {record_every: 20, max_strain: 0.01}   # finer sampling of the peak; room for a late peak (low E, high t)
  free:                    # prior box [their unit], uniform in the sampling space (log: log-uniform)
    cohesion: {range: [4.0e+6, 16.0e+6], scale: log}          # c [Pa]
    tensile_strength: {range: [1.5e+6, 4.5e+6], scale: log}   # t [Pa]
    young: {range: [8.0e+9, 25.0e+9], scale: log}             # particle E [Pa]
    gamma: {range: [1.35, 1.55], scale: linear}               # interaction range [-]
  targets:                 # the calibrate section's targets; uncertainty: the lab's relative one [1]
    ucs: {value: 5.0e+6, uncertainty: 0.03}             # [Pa]
    young_modulus: {value: 4.0e+9, uncertainty: 0.03}   # secant 10-50 % [Pa]
  samples_per_iteration: 12   # N per iteration: 2 x 12 samples x 2 seeds = 48 runs of about 1 s
  iterations: 2            # 0: Sobol points of the prior; 1: drawn from the posterior of iteration 0
  sampler_seed: 1          # seed of the Sobol scrambling and of the proposals
sensitivity:               # `snakemake -j2 sensitivity`: Morris screening on the small box (not part of `all`)
  packing: {method: random, radius: 1.0e-3}   # the calibration case's packing of this profile
  seeds: 1                 # packings per design point
  trajectories: 2          # 2 (6 + 1) = 14 points, each uniaxial and tension: 28 tiny runs
  levels: 4                # grid levels per parameter
  design_seed: 1           # seed of the design and of the bootstrap
  num_resamples: 200       # bootstrap resamples of mu_star_conf
  ranges:                  # [lower, upper] in the parameter's unit
    young: [10.0e+9, 24.0e+9]               # E [Pa]
    poisson: [0.05, 0.3]                    # nu [-]
    tensile_strength: [2.0e+6, 4.5e+6]      # t [Pa]
    cohesion: [6.0e+6, 12.0e+6]             # c [Pa]
    friction_deg: [25.0, 45.0]              # phi_b [deg]
    gamma: [1.3, 1.6]                       # interaction range [-]
packing_table:             # packings counted for Tables 4.2 / 5.2
  methods: [random, hexagonal]   # generators
  radii: [0.8e-3, 1.0e-3]        # radii [m]
  slices: true             # mid-plane slice pictures
gradings:                  # the grading study's curve: Fuller's, q 0.5, 1.5-3 mm diameters
  fuller_quick: {fuller: 0.5, d_min: 1.5e-3, d_max: 3.0e-3}
studies:
  calibration:             # Fig. 5.2, Table 5.1
    packing: {method: random, radius: 1.0e-3}   # base packing
    seeds: 2               # two packings
  size:                    # Fig. 5.4-5.7
    packing: {method: random, radius: 1.0e-3}   # base packing
    vary: {radius: [0.8e-3, 1.0e-3]}            # radii [m]
  gamma:                   # Fig. 5.9
    packing: {method: random, radius: 1.0e-3}   # base packing
    vary: {gamma: [1.3, 1.45]}                  # gamma [-]
  cohesion:                # Fig. 5.10
    packing: {method: random, radius: 1.0e-3}   # base packing
    vary: {cohesion: [7.0e+6, 9.0e+6]}          # cohesion [Pa]
  packing:                 # Fig. 5.20
    packing: {method: random, radius: 1.0e-3}   # base packing
    vary: {method: [random, hexagonal]}         # generators
  fuzz:                    # Fig. 5.24
    packing: {method: random, radius: 1.0e-3}   # base packing
    vary: {fuzz: [0.0, 0.3]}                    # fuzz [-]
  premise:                 # UCS/UTS against gamma (jcfpm.studies.premise): compression and tension
    packing: {method: random, radius: 1.0e-3}   # base packing
    vary: {scene: [uniaxial, tension], gamma: [1.3, 1.45]}   # test scene x gamma [-]
  young:                   # E study: one run besides the default (shared with calibration/base/seed~1)
    packing: {method: random, radius: 1.0e-3}   # base packing
    vary: {young: [10.0e+9, 17.0e+9]}           # E [Pa]
  poisson:                 # nu study: one run besides the default
    packing: {method: random, radius: 1.0e-3}   # base packing
    vary: {poisson: [0.15, 0.3]}                # nu [-]
  friction:                # phi study: one run besides the default
    packing: {method: random, radius: 1.0e-3}   # base packing
    vary: {friction_deg: [25.0, 34.25]}         # phi_b [deg]
  shape:                   # particle shape at equal particle volume (thesis 6.2: clumps, docs/clumps.md)
    packing: {method: random, radius: 1.0e-3}   # base packing: its spheres, or each a dimer of its volume
    vary: {clump: [none, dimer]}                # clump template
  grading:                 # graded packings (thesis 6.2), the curve of gradings below
    packing: {method: random, radius: 1.0e-3}   # base packing (a graded one takes its radii from the curve)
    vary: {grading: [none, fuller_quick]}       # grading curve
  confinement:             # confined compression (jcfpm.studies.confinement): three pressures, one seed
    packing: {method: random, radius: 1.0e-3}   # base packing
    params: {scene: confined, stop_fraction: 0.7, max_strain: 0.01}   # stop 30 % past the peak
    vary: {confining_pressure: [0.0, 1.0e+6, 2.0e+6]}   # sigma_3 [Pa]
stability:                 # speed against accuracy and stability map, small
  packing: {method: random, radius: 1.0e-3}   # the calibration case of this profile
  seed: 1                  # packing seed
  knobs:                   # sweeps (the default run is calibration/base/seed~1)
    dt_safety: [0.4, 0.8, 1.2]      # time-step factor [-]
    strain_rate: [0.25, 0.5, 1.0]   # axial strain rate [1/s]
    damping: [0.2, 0.4]             # Cundall damping [-]
    verlet_margin: [0.05, 0.1]      # neighbour-list margin [R_min]
  size_study: size         # radius sweep from the size study
  seed_study: calibration  # seed band from the calibration study (2 seeds)
  tolerances_pct: [1.0, 2.0]  # UCS error limits [%]
  map:                     # 3 x 2 maps; dt_safety 1.6 diverges on this box (1.4 at gamma 1.45 only)
    max_strain: 0.001      # run length [-]
    dt_safety: [0.8, 1.2, 1.6]   # time-step factors [-]
    gamma: [1.3, 1.45]           # interaction range [-]
    fuzz: [0.0, 0.3]             # radius spread [-]
    method: [random, hexagonal]  # packings [-]
  seed_check:              # re-run on another packing (default and reference added)
    seeds: [2]             # extra seed
    dt_safety: [1.2]       # time-step factor [-]
