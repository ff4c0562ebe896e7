# The five-target inference's probe of the nu band (docs/calibration.md, "The full property set"): on top of
# config/infer_concrete.yaml, the stiffness ratio ks/kn held to the band where the specimen's Poisson's ratio is
# about 0.2 (0.196-0.21 measured) and gamma to 1.5-1.8, one iteration of 16 Sobol points over the rest of the box:
# what the curve's shape E_sec * strain at peak / UCS reaches where nu is on target.  In a folder of its own:
#   snakemake -j2 infer --configfile config/infer_concrete.yaml config/infer_concrete_band.yaml
#   python benchmarks/infer_frontier.py results/inference/posterior.csv
infer:
  free:
    cohesion: {range: [3.0e+6, 30.0e+6], scale: log}          # bond cohesion c [Pa]
    tensile_strength: {range: [1.0e+6, 10.0e+6], scale: log}  # bond tensile strength t [Pa]
    young: {range: [8.0e+9, 40.0e+9], scale: log}             # particle Young's modulus E [Pa]
    gamma: {range: [1.5, 1.8], scale: linear}                 # interaction range [-]
    poisson: {range: [0.19, 0.25], scale: linear}             # ks/kn [-]: the specimen's nu 0.196-0.21
  samples_per_iteration: 16
  iterations: 1
