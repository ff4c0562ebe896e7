# jcfpm full parameter study: thesis chapter 5 on the 50 x 100 mm cylinder.
# Every key is typed, ranged and described in workflow/schemas/config.schema.yaml.
specimen:
  shape: cylinder          # cylinder (thesis Table 4.1) or box
  diameter: 0.05           # cylinder diameter [m]
  height: 0.1              # cylinder height [m]
params:                    # simulation parameters of every run (names as in `jcfpm simulate --param`)
  young: 17.0e+9           # Young's modulus E [Pa] (Table 4.4)
  poisson: 0.15            # Poisson's ratio nu = ks/kn [-] (Table 4.4)
  density: 2400.0          # density [kg/m^3] (Table 4.4)
  tensile_strength: 3.163e+6  # bond tensile strength t [Pa] (Table 4.4)
  cohesion: 9.0e+6         # bond cohesion c [Pa] (Table 4.4)
  friction_deg: 34.25      # local friction angle [deg] (Table 4.4)
  residual_friction_deg: null  # residual friction angle after rupture [deg]; null = friction_deg (Yade)
  softening: 1.0           # tensile softening factor zeta [-]; 1 = Yade (eq. 3.11)
  gamma: 1.45              # interaction range coefficient [-] (Table 4.5)
  damping: 0.4             # Cundall local damping [-] (thesis 4.4.2); a model parameter: 0.2-0.6 moves the UCS -7.0 to +7.6 % (stability study)
  dt_safety: 0.8           # time step / P-wave time step [-] (Yade scripts); stability study: UCS -0.7 % against dt 0.1 (3 seeds), 1.5x below the first divergence (hexagonal at 1.2)
  strain_rate: null        # strain rate [1/s]; null: the scene's (uniaxial 0.5 = 0.05 mm/ms, thesis 4.4.2; stability study: UCS +1.0 % against 0.05 /s, 3 seeds; tension 0.05)
  rate_schedule: constant  # constant or adaptive (fast until the first rupture): adaptive moves compression's UCS by up to 2.9 % and its strain at peak by up to 7 % (docs/performance.md), so not here
  stop_fraction: 0.5       # stop once the stress is below this fraction of the peak [-]
  max_strain: 0.01         # stop at this strain [-]
  max_steps: 2000000       # stop after this many steps
  record_every: 100        # history sampling interval [steps]
  verlet_margin: 0.2       # neighbour-list margin [smallest radius]; results do not depend on it (bit for bit); 0.2: 0.94-1.00x the time of 0.1 on 58 k spheres, 2 threads; 0.3 would break 1 kB a sphere (docs/performance.md)
  yade_compat: false       # true: Yade's stress area and gauge length
  threads: 0               # ignored here: every job uses the rule's threads (snakemake --cores / profile)
seeds: 3                   # default seeds (independent packings) per variant
cluster:                   # what cluster jobs ask for (a local run ignores it; docs/slurm.md)
  max_runtime_min: 1440    # no job asks for more run time [min] (your partition's limit, sinfo -o %l); a longer run continues from its checkpoint in the next submission (retries)
  group_short_min: 10      # runs and packings that ask for at most this [min] form the group short_runs, bundled into sbatch jobs by profiles/slurm (group-components); 0: no group
  numba_cache_dir: null    # where jobs keep the compiled kernels (NUMBA_CACHE_DIR); null: the package's __pycache__ locally, .snakemake/numba-cache in the working folder under a cluster executor
vtk_every: 0               # ParaView frames every N steps of every run, in results/vtk/ (0: none; final states: XDMF beside each run, `snakemake vtk`)
calibrate:                 # `snakemake -j2 calibrate` (not part of `all`): thesis sections 5.1 and 5.3, automated
  packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # the calibrated model (the calibration study's packings)
  seeds: 3                 # packings averaged in every evaluation (the same ones every time)
  params: {record_every: 20}   # on top of `params`: samples every 20 steps, 0.2 % of the peak strain
  free:                    # parameters that move, with bounds [their unit]; c and t move by one factor
    cohesion: [1.0e+6, 40.0e+6]          # bond cohesion c [Pa]
    tensile_strength: [0.3e+6, 15.0e+6]  # bond tensile strength t [Pa]
    young: [2.0e+9, 80.0e+9]             # particle Young's modulus E [Pa]
  targets: {ucs: 13.7206e+6, strain_at_peak: 0.00197}   # Pando & Flores: 1990 psi [Pa] at strain 0.00197 [-]
  tolerance: {ucs: 0.005, strain_at_peak: 0.025}        # relative; the search stops once all are met
  max_evaluations: 10      # evaluations at most per case (each one run per seed)
  alternatives:            # non-uniqueness: the same targets met from other starts
    gamma~1.4: {gamma: 1.4}            # a shorter interaction range [-]
    cohesion~6e+06: {cohesion: 6.0e+6}  # another c / t ratio (start c [Pa])
  multi_test:              # the same starts again with a target from the tension scene (cases NAME+uts)
    targets: {uts: 1.7194e+6}  # Eurocode 2 fctm = 0.30 fck^(2/3) at fck = 13.72 MPa [Pa] (jcfpm.reporting.thesis.CONCRETE_TENSION)
    tolerance: {uts: 0.02}     # relative
  transfer:                # section 5.3, Fig. 5.8: a finer model calibrated to the calibrated 1.25 mm mean curve
    radius: 1.0e-3         # radius of the finer model [m]
    seeds: 2               # its packings (each run costs 2.5x a 1.25 mm run)
infer:                     # `snakemake -j2 infer` (not part of `all`): the posterior of c, t, E given the experiment, gamma 1.45 as in the thesis (jcfpm.studies.infer, docs/calibration.md)
  packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # the calibration study's packings
  seeds: 3                 # packings per sample (the same ones at every sample); their scatter enters the likelihood
  params: {record_every: 20}   # on top of `params`: samples every 20 steps
  free:                    # prior box [their unit], uniform in the sampling space (log: log-uniform)
    cohesion: {range: [3.0e+6, 30.0e+6], scale: log}          # bond cohesion c [Pa]
    tensile_strength: {range: [1.0e+6, 10.0e+6], scale: log}  # bond tensile strength t [Pa]
    young: {range: [8.0e+9, 40.0e+9], scale: log}             # particle Young's modulus E [Pa]
  targets:                 # Pando & Flores (thesis ch. 5), one test: the thesis states no uncertainty (u 0: the noise is the packings' measured scatter) and no lab modulus (E is no target)
    ucs: {value: 13.7206e+6, uncertainty: 0.0}        # 1990 psi [Pa]
    strain_at_peak: {value: 0.00197, uncertainty: 0.0}   # [-]
  samples_per_iteration: 24   # N per iteration: 6 x 24 samples x 3 seeds = 432 runs of the 1.25 mm cylinder, 54 min on 2 cores (docs/calibration.md)
  iterations: 6            # 0: Sobol points of the prior; each later one drawn from the posterior so far
  sampler_seed: 1          # seed of the Sobol scrambling and of the proposals
sensitivity:               # `snakemake -j2 sensitivity`: Morris screening (SALib) of six micro parameters, jcfpm.studies.sensitivity, docs/sensitivity.md
  in_all: false            # not part of `snakemake -j2`: 210 runs of the 1.25 mm cylinder (uniaxial and tension 12 117 s of runs, about 1 h 40 min on 2 cores; the confined runs about as much again; docs/sensitivity.md)
  packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # the calibration case's packing
  seeds: 1                 # packings per design point (outputs are their mean; the same packing at every point)
  trajectories: 10         # Morris trajectories r: r (k + 1) = 70 design points for k = 6 parameters
  levels: 4                # grid levels per parameter (SALib num_levels)
  design_seed: 1           # seed of the design and of the bootstrap of mu_star_conf
  scenes: [uniaxial, tension, confined]  # tests at every point: UCS, modulus, strain at peak, Poisson's ratio; UTS; sigma_1 at confining_pressure and k
  confining_pressure: 4.0e+6   # sigma_3 of the confined runs [Pa]: k = (sigma_1 - UCS) / sigma_3, the secant over 0-4 MPa
  num_resamples: 1000      # bootstrap resamples of the confidence interval of mu_star
  ranges:                  # [lower, upper] in the parameter's unit, around Table 4.4 / 4.5
    young: [10.0e+9, 24.0e+9]               # particle Young's modulus E [Pa] (17 GPa)
    poisson: [0.05, 0.3]                    # stiffness ratio nu = ks/kn [-] (0.15)
    tensile_strength: [2.0e+6, 4.5e+6]      # bond tensile strength t [Pa] (3.163 MPa)
    cohesion: [6.0e+6, 12.0e+6]             # bond cohesion c [Pa] (9 MPa)
    friction_deg: [25.0, 45.0]              # local friction angle phi_b [deg] (34.25)
    gamma: [1.3, 1.6]                       # interaction range [-] (1.45)
packing_table:             # Tables 4.2 / 5.2, Fig. 4.1 / 5.19: packings generated and counted only
  methods: [random, hexagonal]                         # generators compared
  radii: [0.25e-3, 0.5e-3, 0.75e-3, 1.0e-3, 1.25e-3]   # radii [m] (Table 4.2)
  seeds: 4                 # random packings per radius: Table 4.2 gives their mean and range
  slices: true             # mid-plane slice picture of every packing
gradings:                  # grading curves a study's packing.grading names (docs/packings.md): Fuller's, 1.25-4 mm diameters (d_max/2 must stay below a quarter of the smallest specimen side: 4 mm fits the 10 mm quick box too)
  fuller_05: {fuller: 0.5, d_min: 1.25e-3, d_max: 4.0e-3}   # q 0.5: the densest continuous grading
  fuller_03: {fuller: 0.3, d_min: 1.25e-3, d_max: 4.0e-3}   # q 0.3: more fines
studies:
  calibration:             # Fig. 5.2, Table 5.1: 1.25 mm random packing, thesis parameters
    description: calibration case against Pando and Flores
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing
    seeds: 3               # seeds for this study
  size:                    # Fig. 5.4-5.7: particle size
    description: effect of particle size
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing
    vary: {radius: [0.25e-3, 0.5e-3, 0.75e-3, 1.0e-3, 1.25e-3]}   # radii [m]; 0.25 mm: Table 4.2's finest, which the thesis did not run
    seeds: 3               # seeds per radius (the 1.25 mm seeds are the calibration runs)
    seeds_of: {radius: {0.25e-3: 1}}   # one 0.25 mm run (1.6 M spheres): about 6 h on 2 cores, checkpointed (docs/studies.md)
  gamma:                   # Fig. 5.9: interaction range
    description: influence of the interaction range
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing
    vary: {gamma: [1.2, 1.3, 1.4, 1.45, 1.5]}               # gamma [-]
    seeds: 3               # seeds per variant
  cohesion:                # Fig. 5.10: cohesion
    description: influence of cohesion
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing
    vary: {cohesion: [5.0e+6, 7.0e+6, 9.0e+6, 11.0e+6, 13.0e+6]}  # cohesion [Pa]
    seeds: 3               # seeds per variant
  packing:                 # Fig. 5.17-5.20, Table 5.2: random against hexagonal
    description: random against hexagonal packing
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing
    vary: {method: [random, hexagonal], radius: [0.75e-3, 1.0e-3, 1.25e-3]}  # generators x radii [m]; 0.5 mm left out: hexagonal 0.5 mm alone is ~2 h here
    seeds: 1               # hexagonal packings do not depend on the seed
  fuzz:                    # Fig. 5.21-5.24: poly-disperse packings
    description: poly-disperse packings (fuzz)
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing
    vary: {fuzz: [0.0, 0.2, 0.4, 0.6]}                      # fuzz [-]
    seeds: 3               # seeds per variant
  premise:                 # the thesis' premise (abstract, 3.2.2): UCS/UTS against gamma (jcfpm.studies.premise)
    description: compressive against tensile strength over the interaction range
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing
    vary: {scene: [uniaxial, tension], gamma: [1.2, 1.3, 1.4, 1.5, 1.6]}  # test scene x gamma [-]
    seeds: 3               # seeds per variant (a seed's two tests share its packing)
  young:                   # thesis 6.2 (future work): the particle Young's modulus E
    description: influence of the particle Young's modulus E
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing
    vary: {young: [10.0e+9, 13.5e+9, 17.0e+9, 20.5e+9, 24.0e+9]}   # E [Pa], Table 4.4: 17 GPa (its runs are the calibration study's)
    seeds: 3               # seeds per variant
  poisson:                 # thesis 6.2: the Poisson's ratio nu = ks/kn of the contacts
    description: influence of the contact stiffness ratio nu = ks/kn
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing
    vary: {poisson: [0.05, 0.1, 0.15, 0.2, 0.3]}            # nu [-], Table 4.4: 0.15
    seeds: 3               # seeds per variant
  friction:                # thesis 6.2: the local (bond) friction angle phi_b
    description: influence of the local friction angle
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing
    vary: {friction_deg: [20.0, 27.0, 34.25, 40.0, 45.0]}   # phi_b [deg], Table 4.4: 34.25
    seeds: 3               # seeds per variant
  shape:                   # thesis 6.2 (future work): other particle shapes, rigid clumps of the sphere's volume (docs/clumps.md)
    description: particle shape at equal particle volume (clumps)
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing: its spheres, or each a clump of its volume
    vary: {clump: [none, dimer, trimer, tetrahedron], scene: [uniaxial, tension]}   # template x test (UCS and UTS)
    seeds: 3               # seeds per variant (a seed's clumps replace that seed's spheres)
  shape_premise:           # the premise (UCS/UTS against gamma, the premise study's for spheres) for the best clump, dimers
    description: compressive against tensile strength over the interaction range, dimer clumps
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0, clump: dimer}   # the shape study's dimer packings
    vary: {scene: [uniaxial, tension], gamma: [1.2, 1.3, 1.4, 1.5, 1.6]}  # test scene x gamma [-]
    seeds: 3               # seeds per variant
  grading:                 # thesis 6.2: graded poly-disperse packings (the curves of gradings below; fuzz: the fuzz study)
    description: graded packings against the mono-disperse one
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing (a graded one takes its radii from its curve)
    vary: {grading: [none, fuller_05, fuller_03]}          # grading curve
    seeds: 3               # seeds per variant
  confinement:             # confined compression, sigma_1 against sigma_3 (jcfpm.studies.confinement, `snakemake -j2 confinement`)
    description: strength under a lateral confining pressure, Mohr-Coulomb fit
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # the calibration case's packings
    params: {scene: confined, stop_fraction: 0.7, max_strain: 0.02}   # stop 30 % past the peak (a confined specimen keeps much of it); room for the later peaks
    vary: {confining_pressure: [0.0, 0.5e+6, 1.0e+6, 2.0e+6, 4.0e+6, 8.0e+6]}   # sigma_3 [Pa]; 0: the uniaxial test in the confined scene
    seeds: 3               # seeds per pressure (the calibration case's packings)
  shape_confinement:       # the confinement slope k = d sigma_1 / d sigma_3 of each shape (jcfpm.studies.slopes, `snakemake -j2 slopes`)
    description: confined compression of each particle shape, the slope k
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # the shape study's packings
    params: {scene: confined, stop_fraction: 0.7, max_strain: 0.02}   # as the confinement study (its sphere runs are shared)
    vary: {clump: [none, dimer, trimer, tetrahedron], confining_pressure: [0.0, 2.0e+6]}   # template x sigma_3 [Pa]: k is the chord over 0-2 MPa
    seeds: 1               # one seed: a clump's or graded confined run at 2 MPa takes 10-20 min on one core
  grading_confinement:     # the confinement slope k of the graded packings
    description: confined compression of the graded packings, the slope k
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # the grading study's packings
    params: {scene: confined, stop_fraction: 0.7, max_strain: 0.02}   # as the confinement study
    vary: {grading: [none, fuller_05, fuller_03], confining_pressure: [0.0, 2.0e+6]}   # grading curve x sigma_3 [Pa]
    seeds: 1               # as shape_confinement
  splitting:               # Brazilian splitting strength against direct tension and the UCS (jcfpm.studies.splitting, `snakemake -j2 splitting`)
    description: splitting (Brazilian) and direct tensile strength of the calibration case
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # the calibration case's packings (their UCS: the calibration study's runs)
    vary: {scene: [tension, brazilian]}   # direct tension (0.05 /s) and the Brazilian test (0.3 /s, bearing strips b/D 1/6)
    seeds: 3               # seeds (a seed's three tests share its packing); no quick-profile version: the Brazilian scene needs a cylinder
stability:                 # `snakemake -j2 stability` (also in `all`): speed against accuracy and stability map
  enabled: true            # run the stability study
  packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # the calibration case
  seed: 1                  # packing seed of every sweep and map run
  knobs:                   # one sweep per knob, the other parameters at `params`; the default run is calibration/base/seed~1
    dt_safety: [0.1, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2]          # time step / P-wave time step [-]; reference: the smallest
    strain_rate: [0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0]  # axial strain rate [1/s]; reference: the slowest
    damping: [0.0, 0.1, 0.2, 0.4, 0.6, 0.8]                 # Cundall damping [-]; reference: the slowest-rate run
    verlet_margin: [0.02, 0.05, 0.1, 0.2, 0.3, 0.5]         # neighbour-list margin [R_min]; reference: the slowest-rate run
  size_study: size         # the radius sweep: that study's runs of `seed` (errors against its finest radius)
  seed_study: calibration  # its seeds give the seed-to-seed band of the figures
  tolerances_pct: [1.0, 2.0]  # UCS error limits [%]: the report names the cheapest setting under each
  map:                     # stability map: short runs to max_strain
    max_strain: 0.001      # run length [-] (about half the peak strain)
    dt_safety: [0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0]     # time-step factors [-] (x axis of both maps)
    gamma: [1.2, 1.3, 1.4, 1.45, 1.5]                       # interaction range [-]: bonds per sphere (map against gamma)
    fuzz: [0.0, 0.2, 0.4, 0.6]                              # radius spread [-]: smaller spheres set dt (map against fuzz)
    method: [random, hexagonal]                             # packing [-]: the lattice has 17 bonds per sphere (map against packing)
  seed_check:              # re-run these sweep values on more packings (default and reference added): seed means
    seeds: [2, 3]          # extra packing seeds
    dt_safety: [1.0, 1.2]  # the cheaper time steps of the sweep [-]
    strain_rate: [0.1, 0.2, 1.0]   # the slower rates and the next faster one [1/s]
