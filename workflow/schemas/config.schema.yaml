$schema: "https://json-schema.org/draft/2020-12/schema"
description: jcfpm parameter-study configuration (config/config.yaml, config/quick.yaml)
type: object
additionalProperties: false
definitions:
  radius:
    type: number
    exclusiveMinimum: 0
    maximum: 0.1
    description: sphere radius [m]
  packing:
    type: object
    additionalProperties: false
    description: base packing of a study
    properties:
      method: {type: string, enum: [random, relaxed, hexagonal, rsa], default: random, description: packing generator}
      radius: {$ref: "#/definitions/radius", default: 0.00125}
      fuzz: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.0, description: "relative radius spread R (1 ± fuzz) [-]"}
  study_packing:
    type: object
    additionalProperties: false
    description: "a study's packings: generated (method, radius, fuzz; the specimen section's shape and size), or its own files (file or folder, with shape and size: jcfpm.studies.design.own_packings); the generator keys have no schema default here so that an own packing gets none (unset: random, 0.00125 m, 0)"
    properties:
      method: {type: string, enum: [random, relaxed, hexagonal, rsa], description: "packing generator (unset: random)"}
      radius: {$ref: "#/definitions/radius", description: "sphere radius [m] (unset: 0.00125)"}
      fuzz: {type: number, minimum: 0, exclusiveMaximum: 1, description: "relative radius spread R (1 ± fuzz) [-] (unset: 0)"}
      clump: {type: string, enum: [none, sphere, dimer, trimer, tetrahedron], description: "every sphere a rigid clump of this template and its volume (jcfpm pack --clump; docs/clumps.md); unset: none"}
      grading: {type: string, pattern: "^[A-Za-z0-9_]+$", description: "a graded packing: the name of a curve of the gradings section (method random, fuzz 0; its radius is then not used); unset: none"}
      file: {type: string, minLength: 1, description: "the study's own packing file (jcfpm HDF5 or Yade text x y z r [clumpId]), relative to the working folder: one run per variant (seed 1); not with method, radius, fuzz"}
      folder: {type: string, minLength: 1, description: "a folder of the study's own packing files (*.txt, *.h5, *.hdf5), relative to the working folder: the seeds are its files sorted by name (seed k: the k-th); the study's seeds is not used"}
      shape: {type: string, enum: [cylinder, box], description: "specimen shape of the own packings (required for Yade text files, which carry none; a jcfpm packing's own must agree): jcfpm simulate --shape"}
      diameter: {type: number, exclusiveMinimum: 0, maximum: 10, description: "cylinder diameter [m] (shape: cylinder); unset: the packing's, else the sphere extent"}
      height: {type: number, exclusiveMinimum: 0, maximum: 10, description: "cylinder height [m] (shape: cylinder); unset: the packing's, else the sphere extent"}
      box:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 10}
        minItems: 3
        maxItems: 3
        description: "box size lx, ly, lz [m] (shape: box); unset: the packing's, else the sphere extent"
  infer_free:
    type: object
    additionalProperties: false
    description: "a free parameter of the inference: its prior range and scale"
    properties:
      range: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "[lower, upper] in the parameter's unit"}
      scale: {type: string, enum: [log, linear], description: "log: log-uniform prior (sampled in ln x), linear: uniform; required, no default"}
    required: [range, scale]
  infer_target:
    type: object
    additionalProperties: false
    description: "a target of the inference"
    properties:
      value: {type: number, exclusiveMinimum: 0, description: "target value [the output's unit]"}
      uncertainty: {type: number, minimum: 0, maximum: 1, description: "the lab's relative uncertainty u [1] (sigma^2 = s^2 / n_seeds + u^2)"}
    required: [value, uncertainty]
  study:
    type: object
    additionalProperties: false
    description: one parameter study (a section of thesis chapter 5)
    properties:
      enabled: {type: boolean, default: true, description: run this study}
      description: {type: string, default: "", description: what the study reproduces}
      packing: {$ref: "#/definitions/study_packing"}
      params_file: {type: string, minLength: 1, description: "parameter file (YAML or JSON, NAME: VALUE or a params: section: the params.yaml of jcfpm calibrate), relative to the working folder; a run's parameters: the top-level params, then this file, then the study's params, then its vary values (a later one wins)"}
      params: {type: object, default: {}, description: "parameter overrides for this study (names as in params), over params_file"}
      vary:
        type: object
        default: {}
        description: "key -> list of values; keys: method, radius, fuzz or any parameter name; several keys: all combinations"
        additionalProperties: {type: array, minItems: 1}
      seeds: {type: integer, minimum: 1, maximum: 100, default: 1, description: packings (seeds) per variant}
      seeds_of:
        type: object
        description: "KEY -> {VALUE: seeds}: the seeds of the variants whose varied KEY is VALUE, instead of seeds (a costly radius: fewer); KEY one of vary's keys, VALUE one of its values"
        additionalProperties:
          type: object
          additionalProperties: {type: integer, minimum: 1, maximum: 100}
    required: [packing]
properties:
  base:
    type: [string, "null"]
    default: config/config.yaml
    description: "the config file this one layers on (Snakefile; a --config value or the last --configfile sets it): unset, config/config.yaml; none (or null): this file is the whole configuration (config/quick.yaml)"
  gradings:
    type: object
    default: {}
    description: "grading curves a study's packing.grading names (jcfpm.specimen.grading, docs/packings.md): NAME: {fuller: Q, d_min: m, d_max: m} (Fuller's curve) or NAME: {file: sieve.csv} (size [m],passing [-])"
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        fuller: {type: number, exclusiveMinimum: 0, maximum: 5, description: "Fuller's exponent Q in P = (d/d_max)^Q [-]"}
        d_min: {type: number, exclusiveMinimum: 0, maximum: 1, description: "smallest diameter [m]"}
        d_max: {type: number, exclusiveMinimum: 0, maximum: 1, description: "largest diameter [m]"}
        file: {type: string, minLength: 1, description: "a sieve table, CSV 'size [m],passing [-]', relative to the working folder"}
  specimen:
    type: object
    additionalProperties: false
    description: specimen shape and size (thesis Table 4.1)
    properties:
      shape: {type: string, enum: [cylinder, box], default: cylinder, description: specimen shape}
      diameter: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.05, description: "cylinder diameter [m]"}
      height: {type: number, exclusiveMinimum: 0, maximum: 10, default: 0.1, description: "cylinder height [m]"}
      box:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 10}
        minItems: 3
        maxItems: 3
        default: [0.01, 0.01, 0.02]
        description: "box size lx, ly, lz [m] (shape: box)"
    default: {}
  params:
    $ref: "params.schema.yaml"
    default: {}
  seeds:
    type: integer
    minimum: 1
    maximum: 100
    default: 3
    description: default number of seeds per variant
  cluster:
    type: object
    additionalProperties: false
    default: {}
    description: "what cluster jobs ask for (jcfpm.studies.resources.cluster_settings; a local run ignores it, docs/slurm.md)"
    properties:
      max_runtime_min: {type: [integer, "null"], minimum: 10, maximum: 1000000, default: 1440, description: "no job asks for more run time [min] (a partition's limit); a longer run continues from its checkpoint in the next submission; null: no cap"}
      group_short_min: {type: number, minimum: 0, maximum: 100000, default: 10, description: "jobs that ask for at most this run time [min] form the group short_runs (profiles/slurm bundles them: group-components); 0: no group"}
      numba_cache_dir: {type: [string, "null"], minLength: 1, default: null, description: "NUMBA_CACHE_DIR of every job (relative to the working folder); null: the package's __pycache__ locally, .snakemake/numba-cache under a cluster executor; an environment's NUMBA_CACHE_DIR wins"}
  vtk_every:
    type: integer
    minimum: 0
    maximum: 100000000
    default: 0
    description: "ParaView frames (VTK, .pvd) every N steps of every run, in results/vtk/{study}/{variant}/seed~S/, an output of the simulate rule (0: none; the final state of every run: the XDMF files beside its run file, `snakemake vtk`)"
  calibrate:
    type: object
    additionalProperties: false
    description: "automatic calibration (`snakemake -j2 calibrate`, jcfpm.studies.calibrate): the main case to the targets, alternatives from other starts, and a finer model to the main case's curve"
    properties:
      packing: {$ref: "#/definitions/packing"}
      seeds: {type: integer, minimum: 1, maximum: 20, default: 3, description: packings (seeds) averaged in every evaluation}
      params: {type: object, default: {}, description: "parameter overrides for the calibration runs (names as in params)"}
      free:
        type: object
        default: {cohesion: [1.0e+6, 40.0e+6], tensile_strength: [0.3e+6, 15.0e+6], young: [2.0e+9, 80.0e+9]}
        description: "parameters that move -> [lower, upper] bound in their unit (cohesion, tensile_strength, young, gamma)"
        additionalProperties: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
      targets:
        type: object
        additionalProperties: false
        default: {ucs: 13.7206e+6, strain_at_peak: 0.00197}
        description: macroscopic targets of the main case
        properties:
          ucs: {type: number, exclusiveMinimum: 0, description: "UCS [Pa]"}
          strain_at_peak: {type: number, exclusiveMinimum: 0, maximum: 0.5, description: "strain at the peak [-]"}
          young_modulus: {type: number, exclusiveMinimum: 0, description: "secant modulus 10-50 % of the peak [Pa]"}
          uts: {type: number, exclusiveMinimum: 0, description: "direct tensile strength [Pa] (every evaluation then runs the tension scene too)"}
          curve: {type: string, description: "CSV of an experimental curve: strain [-], stress [Pa] (sets ucs and strain_at_peak)"}
      tolerance:
        type: object
        additionalProperties: false
        default: {ucs: 0.005, strain_at_peak: 0.025}
        description: relative tolerance per target; the search stops once every target is met
        properties:
          ucs: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          strain_at_peak: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          young_modulus: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          uts: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      multi_test:
        type: object
        additionalProperties: false
        description: "targets from another test scene (uts: direct tension): the main case and every alternative run again with them added (cases NAME+uts), to see whether they remove the non-uniqueness; omit to skip"
        properties:
          targets:
            type: object
            additionalProperties: false
            minProperties: 1
            description: "extra targets (not already in targets)"
            properties:
              uts: {type: number, exclusiveMinimum: 0, description: "direct tensile strength [Pa]"}
              young_modulus: {type: number, exclusiveMinimum: 0, description: "secant modulus 10-50 % of the peak [Pa]"}
          tolerance:
            type: object
            additionalProperties: false
            default: {uts: 0.02}
            description: relative tolerance of the extra targets
            properties:
              uts: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
              young_modulus: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
        required: [targets]
      max_evaluations: {type: integer, minimum: 1, maximum: 200, default: 10, description: evaluations at most per case}
      alternatives:
        type: object
        default: {}
        description: "name -> start-parameter overrides: the same targets from another start (non-uniqueness)"
        additionalProperties: {type: object}
      transfer:
        type: object
        additionalProperties: false
        description: "a finer model calibrated to the main case's mean curve (thesis Fig. 5.8); omit to skip"
        properties:
          radius: {$ref: "#/definitions/radius"}
          seeds: {type: integer, minimum: 1, maximum: 20, default: 2, description: packings of the finer model}
        required: [radius]
    required: [packing]
  infer:
    type: object
    additionalProperties: false
    description: "Bayesian calibration (`snakemake -j2 infer`, jcfpm infer CONFIG.yaml, jcfpm.studies.infer; not part of `all`): the posterior over the free micro parameters given macroscopic targets, by sequential Monte Carlo (Sobol points of the prior, then draws of a weighted Gaussian KDE of the posterior so far, multiple-importance-sampling weights over all samples); results/inference/; without this section: none"
    properties:
      enabled: {type: boolean, default: true, description: run the inference}
      packing: {$ref: "#/definitions/packing", default: {}, description: "the packings of every sample (one per seed, the same at every sample; the pack rule's)"}
      seeds: {type: integer, minimum: 1, maximum: 20, default: 3, description: "packings per sample (outputs: their mean); 1 only if every target states an uncertainty > 0 (the seed scatter needs 2)"}
      params: {type: object, default: {}, description: "parameter overrides for the inference's runs (names as in params), on top of params"}
      free:
        type: object
        minProperties: 1
        additionalProperties: false
        description: "the free parameters and their prior: uniform in the sampling space on [lower, upper] (their unit); scale is required (log: log-uniform)"
        properties:
          young: {$ref: "#/definitions/infer_free", description: "particle Young's modulus E [Pa]"}
          poisson: {$ref: "#/definitions/infer_free", description: "stiffness ratio nu = ks/kn [-]"}
          tensile_strength: {$ref: "#/definitions/infer_free", description: "bond tensile strength t [Pa]"}
          cohesion: {$ref: "#/definitions/infer_free", description: "bond cohesion c [Pa]"}
          friction_deg: {$ref: "#/definitions/infer_free", description: "local friction angle phi_b [deg]"}
          gamma: {$ref: "#/definitions/infer_free", description: "interaction range coefficient [-]"}
      targets:
        type: object
        minProperties: 1
        additionalProperties: false
        description: "macroscopic targets: value [the output's unit] and the lab's relative uncertainty u [1] (required, may be 0: the noise is then the seed scatter alone); the tests each sample runs follow from them"
        properties:
          ucs: {$ref: "#/definitions/infer_target", description: "UCS [Pa] (uniaxial)"}
          strain_at_peak: {$ref: "#/definitions/infer_target", description: "strain at the peak [-] (uniaxial)"}
          young_modulus: {$ref: "#/definitions/infer_target", description: "secant modulus 10-50 % of the peak [Pa] (uniaxial)"}
          poisson_ratio: {$ref: "#/definitions/infer_target", description: "specimen's Poisson's ratio [-] (uniaxial)"}
          uts: {$ref: "#/definitions/infer_target", description: "direct tensile strength [Pa] (tension)"}
          f_sp: {$ref: "#/definitions/infer_target", description: "splitting strength [Pa] (brazilian; a cylinder specimen)"}
          k: {$ref: "#/definitions/infer_target", description: "confinement slope d sigma1 / d sigma3 [-] (confined at confining_pressures; least-squares slope of the peaks)"}
          curve:
            type: object
            additionalProperties: false
            description: "a lab curve: the misfit of the mean uniaxial curve (RMS / lab peak, jcfpm calibrate --curve), target 0"
            properties:
              file: {type: string, minLength: 1, description: "CSV with the units in its header (strain [-], stress [MPa], ...)"}
              uncertainty: {type: number, minimum: 0, maximum: 1, description: "the misfit's stated uncertainty [1] (a fraction of the lab peak)"}
              post_peak: {type: ["number", "null"], exclusiveMinimum: 0, exclusiveMaximum: 1, default: null, description: "misfit grid to where the lab stress has fallen to this fraction after the peak; null: to the peak"}
            required: [file, uncertainty]
      samples_per_iteration: {type: integer, minimum: 2, maximum: 10000, default: 24, description: "samples N of every iteration"}
      iterations: {type: integer, minimum: 1, maximum: 100, default: 4, description: "iterations (0: the prior's Sobol points; each later one drawn from the posterior so far)"}
      temper_ess: {type: ["number", "null"], exclusiveMinimum: 0, maximum: 1, default: null, description: "fit each proposal to the likelihood tempered (L^beta, the largest beta in (0, 1] that keeps this fraction of the samples so far as its ESS; jcfpm.studies.infer.smc.tempered_weights); null: to the posterior itself. The posterior always uses L"}
      kernel_scale: {type: ["number", "null"], exclusiveMinimum: 0, maximum: 1, default: 1, description: "factor on the proposal kernels' standard deviations (the weighted KDE's bandwidth; below 1 the draws stay nearer the weighted samples, for a thin posterior); each iteration's proposal stores the covariance it drew with"}
      sampler_seed: {type: integer, minimum: 0, maximum: 2147483647, default: 1, description: "seed of the Sobol scrambling and of every proposal's draws (the inference is deterministic given it and the runs)"}
      confining_pressures: {type: array, items: {type: number, minimum: 0, maximum: 1.0e+8}, minItems: 2, uniqueItems: true, description: "confined tests' sigma_3 [Pa] (only with the target k)"}
    required: [free, targets]
  sensitivity:
    type: object
    additionalProperties: false
    description: "global sensitivity (jcfpm.studies.sensitivity, `snakemake -j2 sensitivity`): Morris elementary effects (SALib) of the micro parameters on UCS, initial modulus, strain at peak, Poisson's ratio (uniaxial) and UTS (tension); results/sensitivity/; without this section: none"
    default: {enabled: false}
    properties:
      enabled: {type: boolean, default: true, description: run the sensitivity study}
      in_all: {type: boolean, default: false, description: "part of `snakemake all` (its cost: trajectories (k + 1) x scenes x seeds runs)"}
      packing: {$ref: "#/definitions/packing", default: {}}
      seeds: {type: integer, minimum: 1, maximum: 20, default: 1, description: "packings per design point (outputs are their mean; the same packings at every point)"}
      trajectories: {type: integer, minimum: 2, maximum: 200, default: 10, description: "Morris trajectories r: r (k + 1) design points"}
      levels: {type: integer, minimum: 2, maximum: 20, default: 4, description: "grid levels per parameter (SALib num_levels)"}
      design_seed: {type: integer, minimum: 0, maximum: 1000000, default: 1, description: "seed of the design and of the bootstrap"}
      scenes: {type: array, items: {type: string, enum: [uniaxial, tension, confined]}, minItems: 1, uniqueItems: true, default: [uniaxial, tension], description: "tests run at every design point (confined: adds sigma1_confined and the Mohr-Coulomb slope k)"}
      confining_pressure: {type: number, exclusiveMinimum: 0, maximum: 1.0e+8, default: 4.0e+6, description: "confined scene's pressure at every design point [Pa]"}
      num_resamples: {type: integer, minimum: 10, maximum: 100000, default: 1000, description: "bootstrap resamples of mu_star_conf (95 %)"}
      params: {type: object, default: {}, description: "parameter overrides for the design's runs (names as in params)"}
      ranges:
        type: object
        additionalProperties: false
        minProperties: 2
        description: "parameter -> [lower, upper] in its unit: the box the design covers"
        properties:
          young: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, description: "particle Young's modulus E [Pa]"}
          poisson: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}, minItems: 2, maxItems: 2, description: "stiffness ratio nu = ks/kn [-]"}
          tensile_strength: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2, description: "bond tensile strength t [Pa]"}
          cohesion: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2, description: "bond cohesion c [Pa]"}
          friction_deg: {type: array, items: {type: number, minimum: 0, exclusiveMaximum: 90}, minItems: 2, maxItems: 2, description: "local friction angle phi_b [deg]"}
          gamma: {type: array, items: {type: number, minimum: 1}, minItems: 2, maxItems: 2, description: "interaction range coefficient [-]"}
    # ranges are required only when the study is enabled: jcfpm.studies.sensitivity.section checks that (a schema
    # `required` would also reject the disabled default that a config without this section gets)
  packing_table:
    type: object
    additionalProperties: false
    description: packings generated for Tables 4.2 / 5.2 and Fig. 4.1 / 5.19 (counted, not simulated)
    properties:
      methods: {type: array, items: {type: string, enum: [random, relaxed, hexagonal, rsa]}, default: [random, hexagonal], description: generators}
      radii: {type: array, items: {$ref: "#/definitions/radius"}, default: [], description: "radii [m]"}
      seeds: {type: integer, minimum: 1, maximum: 100, default: 1, description: "seeds per random packing (Table 4.2 gives their mean and range)"}
      slices: {type: boolean, default: true, description: "draw a mid-plane slice of every packing (Fig. 5.11-5.18, 5.21-5.23)"}
    default: {}
  stability:
    type: object
    additionalProperties: false
    description: "speed against accuracy and stability map (jcfpm.studies.stability, `snakemake -j2 stability`): one sweep per knob on one packing, errors against converged references, short runs for the map; results/stability/, results/figures/stability_*; without this section: none"
    default: {enabled: false}
    properties:
      enabled: {type: boolean, default: true, description: run the stability study (part of `all` when enabled)}
      packing: {$ref: "#/definitions/packing", default: {}}
      seed: {type: integer, minimum: 1, maximum: 100, default: 1, description: packing seed of every sweep and map run}
      knobs:
        type: object
        additionalProperties: false
        default: {}
        description: "knob -> values, one sweep each, the other parameters at `params` (empty: not swept); ranges as in params"
        properties:
          dt_safety: {type: array, items: {$ref: "params.schema.yaml#/properties/dt_safety"}, default: [], description: "time-step factors [-]; reference: the smallest that does not diverge"}
          strain_rate: {type: array, items: {$ref: "params.schema.yaml#/properties/strain_rate"}, default: [], description: "axial strain rates [1/s]; reference: the slowest"}
          damping: {type: array, items: {$ref: "params.schema.yaml#/properties/damping"}, default: [], description: "Cundall damping [-]; reference: the slowest-rate run"}
          verlet_margin: {type: array, items: {$ref: "params.schema.yaml#/properties/verlet_margin"}, default: [], description: "neighbour-list margins [R_min]; reference: the slowest-rate run"}
      size_study: {type: ["string", "null"], default: null, description: "study whose runs of `seed` are the radius sweep (it must vary radius alone; errors against its finest radius); null: none"}
      seed_study: {type: ["string", "null"], default: null, description: "study whose seeds give the seed-to-seed band (it must vary nothing); null: none"}
      tolerances_pct:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 100}
        minItems: 1
        default: [1.0, 2.0]
        description: "UCS error limits [%]: the report names the cheapest setting under each"
      map:
        type: object
        additionalProperties: false
        default: {}
        description: "stability map: dt_safety against gamma and against fuzz, short runs (a map needs dt_safety and its axis)"
        properties:
          max_strain: {$ref: "params.schema.yaml#/properties/max_strain", default: 0.001, description: "length of the map runs [-]"}
          dt_safety: {type: array, items: {$ref: "params.schema.yaml#/properties/dt_safety"}, default: [], description: "time-step factors [-] (x axis)"}
          gamma: {type: array, items: {$ref: "params.schema.yaml#/properties/gamma"}, default: [], description: "interaction range [-] (y axis of the gamma map; empty: no map)"}
          fuzz: {type: array, items: {$ref: "#/definitions/packing/properties/fuzz"}, default: [], description: "radius spread [-] (y axis of the fuzz map; empty: no map)"}
          method: {type: array, items: {type: string, enum: [random, relaxed, hexagonal, rsa]}, default: [], description: "packing generators (y axis of the packing map: bonds per sphere; empty: no map)"}
      seed_check:
        type: object
        additionalProperties: false
        default: {}
        description: "some sweep values re-run on more packings (the knob's default and reference added), to tell the default's error from one packing's noise on seed means; empty: none"
        properties:
          seeds: {type: array, items: {type: integer, minimum: 1, maximum: 100}, minItems: 1, description: "extra packing seeds (not stability.seed)"}
          dt_safety: {type: array, items: {$ref: "params.schema.yaml#/properties/dt_safety"}, description: "values of stability.knobs.dt_safety to re-run"}
          strain_rate: {type: array, items: {$ref: "params.schema.yaml#/properties/strain_rate"}, description: "values of stability.knobs.strain_rate to re-run"}
          damping: {type: array, items: {$ref: "params.schema.yaml#/properties/damping"}, description: "values of stability.knobs.damping to re-run"}
          verlet_margin: {type: array, items: {$ref: "params.schema.yaml#/properties/verlet_margin"}, description: "values of stability.knobs.verlet_margin to re-run"}
  studies:
    type: object
    description: the studies, by name (calibration, size, gamma, cohesion, packing, fuzz, or your own)
    properties:
      confinement:
        description: "confined compression (jcfpm.studies.confinement, `snakemake -j2 confinement`): the confined scene at every confining pressure; sigma_1 at the peak against sigma_3, Mohr-Coulomb fit; results/confinement/"
        allOf:
          - $ref: "#/definitions/study"
          - properties:
              params:
                properties:
                  scene: {const: confined, description: "the confined scene (jcfpm.scenes.confined)"}
                required: [scene]
              vary:
                properties:
                  confining_pressure:
                    type: array
                    minItems: 2
                    items: {type: number, minimum: 0, maximum: 1.0e+8}
                    description: "confining pressures sigma_3 [Pa] (0: the uniaxial test); the fit needs two that pass their peak"
                required: [confining_pressure]
            required: [params, vary]
      splitting:
        description: "the splitting test (jcfpm.studies.splitting, `snakemake -j2 splitting`): direct tension and the Brazilian scene on the same packings, read with the calibration study's UCS; results/splitting/ (the Brazilian scene needs a cylinder specimen)"
        allOf:
          - $ref: "#/definitions/study"
          - properties:
              vary:
                properties:
                  scene:
                    type: array
                    items: {enum: [tension, brazilian]}
                    minItems: 2
                    uniqueItems: true
                    description: "the two tests: tension and brazilian"
                required: [scene]
            required: [vary]
      poisson:
        description: "the contact stiffness ratio nu = ks/kn (thesis 6.2); with the calibration study, jcfpm.studies.poisson (`snakemake -j2 poisson`): the specimen's Poisson's ratio and dilatancy onset against the particle nu; results/poisson/"
        allOf:
          - $ref: "#/definitions/study"
          - properties:
              vary:
                properties:
                  poisson:
                    type: array
                    minItems: 1
                    items: {$ref: "params.schema.yaml#/properties/poisson"}
                    description: "particle nu = ks/kn [-]"
                required: [poisson]
            required: [vary]
    additionalProperties: {$ref: "#/definitions/study"}
    minProperties: 1
required: [studies]
