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
      method: {type: string, enum: [random, hexagonal, rsa], default: random, description: packing generator}
      radius: {$ref: "#/definitions/radius", default: 0.00125}
      fuzz: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.0, description: "relative radius spread R (1 ± fuzz) [-]"}
  study:
    type: object
    additionalProperties: false
    description: one parameter study (a section of thesis chapter 5)
    properties:
      enabled: {type: boolean, default: true, description: run this study}
      description: {type: string, default: "", description: what the study reproduces}
      packing: {$ref: "#/definitions/packing"}
      params: {type: object, default: {}, description: parameter overrides for this study (names as in params)}
      vary:
        type: object
        default: {}
        description: "key -> list of values; keys: method, radius, fuzz or any parameter name; several keys: all combinations"
        additionalProperties: {type: array, minItems: 1}
      seeds: {type: integer, minimum: 1, maximum: 100, default: 1, description: packings (seeds) per variant}
    required: [packing]
properties:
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
  vtk_every:
    type: integer
    minimum: 0
    maximum: 100000000
    default: 0
    description: "ParaView files every N steps for every run, in results/vtk/{study}/{variant}/seed~S/ (0: none)"
  packing_table:
    type: object
    additionalProperties: false
    description: packings generated for Tables 4.2 / 5.2 and Fig. 4.1 / 5.19 (counted, not simulated)
    properties:
      methods: {type: array, items: {type: string, enum: [random, hexagonal, rsa]}, default: [random, hexagonal], description: generators}
      radii: {type: array, items: {$ref: "#/definitions/radius"}, default: [], description: "radii [m]"}
      slices: {type: boolean, default: true, description: "draw a mid-plane slice of every packing (Fig. 5.11-5.18, 5.21-5.23)"}
    default: {}
  studies:
    type: object
    description: the studies, by name (calibration, size, gamma, cohesion, packing, fuzz, or your own)
    additionalProperties: {$ref: "#/definitions/study"}
    minProperties: 1
required: [studies]
