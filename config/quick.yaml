# jcfpm quick profile: every study on a small box specimen with few variants (a few minutes).
# The test suite runs it end to end. Keys as in config/config.yaml (schema: workflow/schemas/config.schema.yaml).
specimen:
  shape: box               # small box specimen
  box: [0.01, 0.01, 0.02]  # lx, ly, lz [m]
params:                    # thesis parameters (defaults of jcfpm simulate) except:
  max_strain: 0.006        # stop at this strain [-] if the stress has not dropped yet
seeds: 1                   # seeds per variant
packing_table:             # packings counted for Tables 4.2 / 5.2
  methods: [random, hexagonal]   # generators
  radii: [0.8e-3, 1.0e-3]        # radii [m]
  slices: true             # mid-plane slice pictures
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
