$schema: "https://json-schema.org/draft/2020-12/schema"
title: incline study configuration
description: >
  The study's configuration (config.yaml). `scale` picks one of `scales`; a parameter given at
  the top level (for example `--config n_grains=400`) overrides that scale's value. Reduced
  units throughout (<d> = <m> = g = 1, docs/conventions.md); angles in degrees.
type: object
additionalProperties: false
required: [scale, scales]

$defs:
  angle_list:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: number, minimum: 0, exclusiveMaximum: 45}
  rule_resources:
    type: object
    additionalProperties: false
    properties:
      mem_mb: {type: integer, minimum: 100, description: "memory of one job, MB"}
      runtime: {type: integer, minimum: 1, description: "wall time of one job, minutes"}
  params:
    type: object
    additionalProperties: false
    properties:
      preps:
        description: preparation protocols (GG grain by grain, RL rain-like, AV avalanched)
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: string, enum: [GG, RL, AV]}
        default: [GG, RL, AV]
      alphas:
        description: >
          substrate tilt angles alpha, degrees, in [0, 45): one list for every preparation, or
          a mapping from preparation to its own list. Layers above alpha_c flow: recorded as
          outcomes, left out of the averages and counted.
        oneOf:
          - $ref: "#/$defs/angle_list"
          - type: object
            additionalProperties: false
            minProperties: 1
            properties:
              GG: {$ref: "#/$defs/angle_list"}
              RL: {$ref: "#/$defs/angle_list"}
              AV: {$ref: "#/$defs/angle_list"}
        default: [0, 15]
      alpha_fractions:
        description: >
          the study's angles as fractions of each preparation's alpha_c, in [0, 1) (checked
          before any job, naming the entry): one list for every preparation, or a mapping
          from preparation to its own list. Given, the alpha_c scan runs first (at the
          study's N and aspect unless alpha_c sets them) and each angle is fraction x
          alpha_c rounded down to a multiple of `alpha_grid`; a preparation whose scan
          found no static layer gets no study layers (logged). Give either `alphas` or
          `alpha_fractions` at one level; a top-level one replaces the scale's other.
        oneOf:
          - type: "null"
          - {type: array, minItems: 1, items: {type: number}}
          - type: object
            additionalProperties: false
            minProperties: 1
            properties:
              GG: {type: array, minItems: 1, items: {type: number}}
              RL: {type: array, minItems: 1, items: {type: number}}
              AV: {type: array, minItems: 1, items: {type: number}}
        default: null
      alpha_grid:
        description: >
          degrees; the angles made from `alpha_fractions` are rounded down to multiples of
          it (0.25 gives wildcards such as 15.75; any multiple of 0.25, or of a power of
          1/2, is written exactly)
        type: number
        exclusiveMinimum: 0
        maximum: 5
        default: 0.25
      seeds:
        description: seeds of the layers of each (prep, alpha), one layer per seed
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0, exclusiveMaximum: 9223372036854775808}
        default: [0]
      n_grains:
        description: number of mobile grains N of a layer
        type: integer
        minimum: 20
        default: 200
      aspect:
        description: aspect ratio h/L used to size the periodic box (the paper's is about 1/6)
        type: number
        exclusiveMinimum: 0
        maximum: 10
        default: 0.1667
      mu:
        description: Coulomb friction coefficient of the contacts
        type: number
        minimum: 0
        maximum: 10
        default: 0.5
      kn:
        description: normal contact stiffness, <m> g / <d>
        type: number
        exclusiveMinimum: 0
        default: 1000.0
      rolling_friction:
        description: >
          rolling friction mu_r of the contacts (rolling moment limited by mu_r R_eff f_n,
          docs/dem.md "Rolling resistance"); 0 = none, the paper's model
        type: number
        minimum: 0
        maximum: 1
        default: 0.0
      max_time:
        description: >
          time limit of a preparation, sqrt(<d>/g); a layer still moving then is `flowing`
          (1000: no layer of the N = 300 scans stopped after 597, docs/prepare.md)
        type: number
        exclusiveMinimum: 0
        default: 1000.0
      prepare_options:
        description: >
          further options of `incline prepare`, name -> value (for example
          {gg_scheme: full, restitution: 0.3}); passed as --name value
        type: object
        default: {}
      n_loads:
        description: load points per layer (12-15 at the paper's scale)
        type: integer
        minimum: 1
        default: 12
      load_batch:
        description: >
          load points per response job; null puts all the loads of a layer in one job (the
          linear solver factorizes once per layer, so that is the fast choice for it)
        type: [integer, "null"]
        minimum: 1
        default: null
      method:
        description: >
          response method: incremental (default: the quasi-static Coulomb path to F0, the
          DEM's slowly loaded response, also near alpha_c), linear (one solve: the
          infinitesimal-load response, linear in F0), or dynamic (the DEM relaxation, load
          applied at once, the paper's method; 12-59 times the incremental's cost at N = 3600)
        type: string
        enum: [linear, incremental, dynamic]
        default: incremental
      thetas:
        description: overload angles theta from +n, degrees, in [-90, 90]
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: -90, maximum: 90}
        default: [0, -60, 60]
      coarse_graining_w:
        description: coarse-graining length w, <d> (a one-letter key cannot be given with --config, hence the long name)
        type: number
        exclusiveMinimum: 0
        default: 6.0
      F0:
        description: overload force F0, <m> g, nonzero (a negative F0 reverses the load)
        type: number
        not: {const: 0}
        default: 1.0
      fit_options:
        description: further options of `incline fit`, name -> value
        type: object
        default: {}
      elastic_direct:
        description: >
          the direct elastic tensor of each static layer (incline elastic-direct): the
          relaxed band (depth / h), the margin (<d>) between it and the measured band, and
          the bootstrap resamples over layers of the aggregate
        type: object
        additionalProperties: false
        properties:
          window:
            type: array
            items: {type: number, minimum: 0, maximum: 1}
            minItems: 2
            maxItems: 2
            default: [0.15, 0.85]
          margin: {type: number, minimum: 0, default: 2.0}
          n_boot: {type: integer, minimum: 0, default: 200}
        default: {window: [0.15, 0.85], margin: 2.0, n_boot: 200}
      micro_epsilon:
        description: quasi-sliding threshold, mobilisation >= 1 - epsilon
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.01
      alpha_c:
        description: >
          the adaptive scan of alpha_c, per preparation, in rounds (docs/prepare.md,
          "alpha_c"): round 0 runs `alphas` (the bracket: one list, or a mapping per
          preparation) with every seed; each later round widens the bracket (by its width,
          down to 0 and up to below 45 deg) while its lowest angle is not all static or its
          highest not all flowing, then bisects the angles where the static fraction crosses
          1/2 until they are `resolution` apart, at most `max_rounds` rounds. The fraction
          that ends static gives alpha_c and the transition width
        type: object
        additionalProperties: false
        properties:
          preps:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: string, enum: [GG, RL, AV]}
            default: [GG, RL, AV]
          alphas:
            oneOf:
              - $ref: "#/$defs/angle_list"
              - type: object
                additionalProperties: false
                minProperties: 1
                properties:
                  GG: {$ref: "#/$defs/angle_list"}
                  RL: {$ref: "#/$defs/angle_list"}
                  AV: {$ref: "#/$defs/angle_list"}
            default: [14, 26]
          seeds:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: integer, minimum: 0, exclusiveMaximum: 9223372036854775808}
            default: [0, 1]
          resolution:
            description: degrees; bisection stops when the crossing is bracketed this closely
            type: number
            exclusiveMinimum: 0
            default: 0.25
          grid:
            description: degrees; the scan's angles are multiples of it
            type: number
            exclusiveMinimum: 0
            maximum: 5
            default: 0.25
          max_rounds: {type: integer, minimum: 1, maximum: 30, default: 10}
          n_grains:
            description: N of the scan's layers; null = the study's n_grains
            type: [integer, "null"]
            minimum: 20
            default: null
          aspect:
            description: aspect of the scan's layers; null = the study's aspect
            type: [number, "null"]
            exclusiveMinimum: 0
            maximum: 10
            default: null
          max_time:
            description: max_time of the scan's layers; null = the study's max_time
            type: [number, "null"]
            exclusiveMinimum: 0
            default: null
        default: {}
      alpha_c_study:
        description: >
          the alpha_c study of issue 19 (docs/alpha_c.md; target `alpha_c_study`): for each
          variant (a named set of `incline prepare` options, e.g. {n_grains: 900, aspect:
          0.1667, kn: 10000}, with optionally its own `preps` and first bracket `alphas`)
          and preparation, the adaptive scan of `alpha_c` (bracket, then bisect to
          `resolution`) with every seed, at the variant's N and aspect (the scale's where
          it gives none). A variant's options win over the scale's prepare_options, mu, kn
          and the study's max_time. Results in results/<scale>/alpha_c_study/
        type: object
        additionalProperties: false
        properties:
          preps:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: string, enum: [GG, RL, AV]}
            default: [GG, RL, AV]
          alphas:
            description: the first bracket, degrees (one list, or a mapping per preparation)
            oneOf:
              - $ref: "#/$defs/angle_list"
              - type: object
                additionalProperties: false
                minProperties: 1
                properties:
                  GG: {$ref: "#/$defs/angle_list"}
                  RL: {$ref: "#/$defs/angle_list"}
                  AV: {$ref: "#/$defs/angle_list"}
            default: {GG: [21, 27], RL: [13, 19], AV: [13, 19]}
          seeds:
            type: array
            minItems: 1
            uniqueItems: true
            items: {type: integer, minimum: 0, exclusiveMaximum: 9223372036854775808}
            default: [0, 1, 2, 3]
          resolution:
            description: degrees; bisection stops when the crossing is bracketed this closely
            type: number
            exclusiveMinimum: 0
            default: 0.25
          grid:
            description: degrees; the scan's angles are multiples of it
            type: number
            exclusiveMinimum: 0
            maximum: 5
            default: 0.25
          max_rounds: {type: integer, minimum: 1, maximum: 30, default: 10}
          max_time:
            description: max_time of the layers (a variant's own max_time wins)
            type: number
            exclusiveMinimum: 0
            default: 1000
          phi_angles:
            description: phi of a scan is the mean over its static layers at this many lowest angles
            type: integer
            minimum: 1
            default: 2
          reference:
            description: >
              the variant the sensitivity variants are compared with (each variant that
              changes one option from it gets a panel of the figure); null = the first
            type: [string, "null"]
            default: null
          run:
            description: the variants to run (null = all); the others stay defined
            type: [array, "null"]
            items: {type: string}
            default: null
          variants:
            description: name -> options of `incline prepare` (plus n_grains, aspect, and its own preps, alphas, resolution)
            type: object
            additionalProperties: {type: [object, "null"]}
            default: {}
        default: {}
      modes:
        description: >
          vibration modes of each static layer (incline modes, docs/modes.md): method full
          (every mode, dense eigh: about 2 (3N)^2 doubles of memory) or lowest (the k lowest
          modes by shift-invert; D(omega) and omega* then only up to the k-th frequency)
        type: object
        additionalProperties: false
        properties:
          method: {type: string, enum: [full, lowest], default: full}
          k: {type: integer, minimum: 1, default: 200}
        default: {}
      figures:
        description: figure output options
        type: object
        additionalProperties: false
        properties:
          dpi: {type: integer, minimum: 50, maximum: 600, default: 150}
        default: {}
      resources:
        description: >
          per-rule resources, rule name -> {mem_mb, runtime (minutes)}, overriding the values
          derived from the rules' cost models (workflow/resources.yaml, fitted to their
          benchmarks, at this scale's N, max_time, loads and angles; docs/cluster.md); a key
          not given keeps its derived value; for prepare and prepare_scan one value for every
          preparation
        type: object
        additionalProperties: false
        properties:
          prepare: {$ref: "#/$defs/rule_resources"}
          prepare_scan: {$ref: "#/$defs/rule_resources"}
          respond: {$ref: "#/$defs/rule_resources"}
          profiles: {$ref: "#/$defs/rule_resources"}
          fit: {$ref: "#/$defs/rule_resources"}
          micro: {$ref: "#/$defs/rule_resources"}
          micro_aggregate: {$ref: "#/$defs/rule_resources"}
          alpha_c: {$ref: "#/$defs/rule_resources"}
          collect: {$ref: "#/$defs/rule_resources"}
          figures: {$ref: "#/$defs/rule_resources"}
          table1: {$ref: "#/$defs/rule_resources"}
          elastic_direct: {$ref: "#/$defs/rule_resources"}
          elastic_direct_aggregate: {$ref: "#/$defs/rule_resources"}
          modes: {$ref: "#/$defs/rule_resources"}
          modes_aggregate: {$ref: "#/$defs/rule_resources"}
        default: {}

properties:
  scale:
    description: the named scale to run, a key of `scales` (smoke, small, paper, or one you add)
    type: string
    default: smoke
  scales:
    description: the named scales, each a full set of parameters (defaults from this schema)
    type: object
    additionalProperties: {$ref: "#/$defs/params"}
    properties:
      smoke: {$ref: "#/$defs/params"}
      small: {$ref: "#/$defs/params"}
      paper: {$ref: "#/$defs/params"}
  # top-level overrides of the chosen scale's parameters (no defaults here: absent = the scale's)
  preps: {$ref: "#/$defs/params/properties/preps"}
  alphas: {$ref: "#/$defs/params/properties/alphas"}
  alpha_fractions: {$ref: "#/$defs/params/properties/alpha_fractions"}
  alpha_grid: {$ref: "#/$defs/params/properties/alpha_grid"}
  seeds: {$ref: "#/$defs/params/properties/seeds"}
  n_grains: {$ref: "#/$defs/params/properties/n_grains"}
  aspect: {$ref: "#/$defs/params/properties/aspect"}
  mu: {$ref: "#/$defs/params/properties/mu"}
  kn: {$ref: "#/$defs/params/properties/kn"}
  rolling_friction: {$ref: "#/$defs/params/properties/rolling_friction"}
  max_time: {$ref: "#/$defs/params/properties/max_time"}
  prepare_options: {$ref: "#/$defs/params/properties/prepare_options"}
  n_loads: {$ref: "#/$defs/params/properties/n_loads"}
  load_batch: {$ref: "#/$defs/params/properties/load_batch"}
  method: {$ref: "#/$defs/params/properties/method"}
  thetas: {$ref: "#/$defs/params/properties/thetas"}
  coarse_graining_w: {$ref: "#/$defs/params/properties/coarse_graining_w"}
  F0: {$ref: "#/$defs/params/properties/F0"}
  fit_options: {$ref: "#/$defs/params/properties/fit_options"}
  micro_epsilon: {$ref: "#/$defs/params/properties/micro_epsilon"}
  elastic_direct: {$ref: "#/$defs/params/properties/elastic_direct"}
  alpha_c: {$ref: "#/$defs/params/properties/alpha_c"}
  alpha_c_study: {$ref: "#/$defs/params/properties/alpha_c_study"}
  modes: {$ref: "#/$defs/params/properties/modes"}
  figures: {$ref: "#/$defs/params/properties/figures"}
  resources: {$ref: "#/$defs/params/properties/resources"}
