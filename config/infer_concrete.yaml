# The five-target inference (docs/calibration.md, "The full property set"): config/config.yaml with its `infer:`
# section replaced by this one (merged over it; every key of the section is set here). Run it in a folder of its own
# or after moving the thesis case's results/inference away, since both write results/inference:
#   snakemake -j2 infer --configfile config/infer_concrete.yaml
# The question: does any parameter set of this model meet the laboratory UCS and strain at peak and Eurocode 2's
# modulus, Poisson's ratio and tensile strength of that concrete together, with gamma and nu free?
infer:
  packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # the calibration study's packings
  seeds: 2                 # packings per sample: two, the fewest that measure the seed scatter (u = 0 targets need it)
  params: {record_every: 20, dt_safety: 0.6}   # on top of `params`: samples every 20 steps; a time step of 0.6 (not
                           # 0.8) of the P-wave one: at 0.8, 10 of the 24 prior points of a first try (gamma up to 1.8,
                           # ks/kn up to 0.6) diverged within 80 steps, 9 with ks/kn >= 0.37, one at 0.30 with 19 bonds
                           # per sphere
  free:                    # prior box [their unit], uniform in the sampling space (log: log-uniform)
    cohesion: {range: [3.0e+6, 30.0e+6], scale: log}          # bond cohesion c [Pa]
    tensile_strength: {range: [1.0e+6, 10.0e+6], scale: log}  # bond tensile strength t [Pa]
    young: {range: [8.0e+9, 40.0e+9], scale: log}             # particle Young's modulus E [Pa]
    gamma: {range: [1.3, 1.8], scale: linear}                 # interaction range [-]: UCS/UTS 5.8-7.4 at 1.3-1.6 (docs/premise.md)
    poisson: {range: [0.05, 0.35], scale: linear}             # stiffness ratio ks/kn [-]: the specimen's nu is
                           # 0.254 - 0.256 ks/kn (docs/confinement.md), so nu 0.2 needs about 0.2; 0.35 gives 0.16
  targets:                 # value [the output's unit], uncertainty: the source's relative one [1]
    ucs: {value: 13.7206e+6, uncertainty: 0.0}          # f_cm: the thesis' laboratory test (1990 psi), no stated uncertainty
    strain_at_peak: {value: 0.00197, uncertainty: 0.0}  # eps_c1: the same test
    young_modulus: {value: 24.19e+9, uncertainty: 0.0}  # E_cm = 22 GPa (f_cm / 10 MPa)^0.3, EC2 Table 3.1 (quartzite); no stated scatter
    poisson_ratio: {value: 0.2, uncertainty: 0.0}       # EC2 3.1.3(4): nu = 0.2 for uncracked concrete
    uts: {value: 1.72e+6, uncertainty: 0.18}            # f_ctm = 0.30 f_ck^(2/3) at f_ck = 13.72 MPa; EC2's 5-95 % fractiles 0.7-1.3 f_ctm: sigma 0.3/1.645
  samples_per_iteration: 24   # N per iteration: 2 x 24 samples x 2 seeds x 2 tests (uniaxial, tension) = 192 runs
  iterations: 2            # 0: Sobol points of the prior; 1 drawn from its posterior (raise it to go on: nothing re-runs)
  sampler_seed: 1          # seed of the Sobol scrambling and of the proposals
