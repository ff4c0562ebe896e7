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
  damping: 0.4             # Cundall local damping [-] (thesis 4.4.2)
  dt_safety: 0.8           # time step / P-wave time step [-] (Yade scripts)
  strain_rate: 0.5         # axial strain rate [1/s] (0.05 mm/ms, thesis 4.4.2)
  stop_fraction: 0.5       # stop once the stress is below this fraction of the peak [-]
  max_strain: 0.01         # stop at this strain [-]
  max_steps: 2000000       # stop after this many steps
  record_every: 100        # history sampling interval [steps]
  verlet_margin: 0.1       # neighbour-list margin [smallest radius]
  yade_compat: false       # true: Yade's stress area and gauge length
  threads: 0               # ignored here: every job uses the rule's threads (snakemake --cores / profile)
seeds: 3                   # default seeds (independent packings) per variant
vtk_every: 0               # ParaView files every N steps of every run, in results/vtk/ (0: none)
packing_table:             # Tables 4.2 / 5.2, Fig. 4.1 / 5.19: packings generated and counted only
  methods: [random, hexagonal]                         # generators compared
  radii: [0.25e-3, 0.5e-3, 0.75e-3, 1.0e-3, 1.25e-3]   # radii [m] (Table 4.2)
  slices: true             # mid-plane slice picture of every packing
studies:
  calibration:             # Fig. 5.2, Table 5.1: 1.25 mm random packing, thesis parameters
    description: calibration case against Pando and Flores
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing
    seeds: 3               # seeds for this study
  size:                    # Fig. 5.4-5.7: particle size
    description: effect of particle size
    packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # base packing
    vary: {radius: [0.5e-3, 0.75e-3, 1.0e-3, 1.25e-3]}      # radii [m]
    seeds: 1               # one seed below 1.25 mm (the 1.25 mm seeds come from the calibration runs)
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
