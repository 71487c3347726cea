# JSON Schema of config.yaml: the workflow's own sections, written by hand.
# The model sections (vehicle, rail, ..., daf) are NOT written here: vtdaf.config.config_schema()
# generates them from vtdaf.model.params.SPEC (units, ranges, choices, defaults) and adds them to this schema,
# so that the workflow's validation and vtdaf.model.params.load_config can never drift apart.
$schema: "https://json-schema.org/draft/2020-12/schema"
description: vtdaf workflow configuration (paper Sec. 4.2 scenario grid plus the model parameters)
type: object
additionalProperties: false
required: [grid]
properties:
  grid:
    type: object
    description: the scenario grid, speeds x lambdas (paper Sec. 4.2, 11 x 12 = 132 scenarios)
    additionalProperties: false
    required: [speeds_kmh, lams]
    properties:
      speeds_kmh:
        type: array
        description: train speeds [km/h]; > 0, each once
        minItems: 1
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0, maximum: 1000}
        default: [5, 50, 100, 150, 200, 250, 300, 350, 400, 450, 500]
      lams:
        type: array
        description: track-spectrum cumulative probabilities lambda [-]; in [0, 1), each once
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: 0, exclusiveMaximum: 1}
        default: [0.0, 0.10, 0.25, 0.50, 0.60, 0.632, 0.70, 0.75, 0.80, 0.90, 0.95, 0.99]
  realisations:
    type: integer
    description: irregularity samples per (v, lambda), seeds 0 ... N-1 [-]
    minimum: 1
    maximum: 1000
    default: 1
  figures:
    type: object
    description: which scenarios the paper's figures show; every speed and lambda must be on the grid
    additionalProperties: false
    default: {}
    properties:
      seed:
        type: integer
        description: realisation shown in Figs. 2-7 [-]
        minimum: 0
        default: 0
      sample_lam:
        type: number
        description: lambda of the sample periodogram of Fig. 2 [-]
        minimum: 0
        exclusiveMaximum: 1
        default: 0.632
      profile_lams:
        type: array
        description: lambdas of the profiles of Fig. 3 [-]
        items: {type: number, minimum: 0, exclusiveMaximum: 1}
        minItems: 1
        uniqueItems: true
        default: [0.25, 0.632, 0.99]
      history_speeds_kmh:
        type: array
        description: speeds of the time histories of Fig. 4 [km/h]
        items: {type: number, exclusiveMinimum: 0}
        minItems: 1
        uniqueItems: true
        default: [5, 250, 400]
      history_lam:
        type: number
        description: lambda of the histories of Figs. 4 and 5 and of the bogie influence length [-]
        minimum: 0
        exclusiveMaximum: 1
        default: 0.632
      longitudinal_speed_kmh:
        type: number
        description: speed of the longitudinal stress distribution of Fig. 5 [km/h]
        exclusiveMinimum: 0
        default: 150
      daf_map_speed_kmh:
        type: number
        description: speed of the DAF map and histogram of Figs. 6 and 7, and of the influence length [km/h]
        exclusiveMinimum: 0
        default: 400
      daf_map_lam:
        type: number
        description: lambda of the DAF map and histogram of Figs. 6 and 7 [-]
        minimum: 0
        exclusiveMaximum: 1
        default: 0.632
      predictor_speed_kmh:
        type: number
        description: speed of the conditional CDFs of Fig. 13 and Table 9's conditional values [km/h]
        exclusiveMinimum: 0
        default: 400
      formats:
        type: array
        description: file formats of every figure, written side by side (results/figures/NAME.png, NAME.pdf, NAME.svg); png is required (the report shows it), pdf and svg are vector copies [-]
        items: {enum: [png, pdf, svg]}
        minItems: 1
        uniqueItems: true
        default: [png]
  output:
    type: object
    description: what the workflow keeps besides its tables and figures
    additionalProperties: false
    default: {}
    properties:
      histories:
        type: string
        enum: [needed, all]
        description: >-
          monitored time histories (results/histories/): 'needed' writes them for the irregularity samples
          whose histories a figure, the influence length or the diagnosis reads (the figure sample's lambda
          and the diagnosis sample, every speed), 'all' for every scenario of the grid (about 2 MB each on the
          paper's track)
        default: needed
  sensitivity:
    type: object
    description: the sensitivity study (rule sensitivity), variants of the model against the paper's characteristic values
    additionalProperties: false
    default: {}
    properties:
      design:
        type: object
        description: the (v, lambda, seed) points every variant runs
        additionalProperties: false
        default: {}
        properties:
          speeds_kmh:
            type: array
            description: train speeds [km/h]; > 0, each once
            minItems: 1
            uniqueItems: true
            items: {type: number, exclusiveMinimum: 0, maximum: 1000}
            default: [100, 150, 200, 300, 400, 500]
          lams:
            type: array
            description: track-spectrum cumulative probabilities lambda [-]; in [0, 1), each once
            minItems: 1
            uniqueItems: true
            items: {type: number, minimum: 0, exclusiveMaximum: 1}
            default: [0.0, 0.632, 0.99]
          seeds:
            type: integer
            description: irregularity samples at every speed for lambda > 0, seeds 0 ... N-1 [-]
            minimum: 1
            maximum: 1000
            default: 3
          seeds_at_lam0:
            type: integer
            description: irregularity samples at lambda = 0, where the seed does not matter [-]
            minimum: 1
            maximum: 1000
            default: 1
          extra_seeds:
            type: object
            description: points run with more samples
            additionalProperties: false
            default: {}
            properties:
              points:
                type: array
                description: (v [km/h], lambda [-]) pairs
                items: {type: array, minItems: 2, maxItems: 2, items: {type: number, minimum: 0}}
                default: [[400, 0.632], [400, 0.99]]
              n:
                type: integer
                description: samples at those points, seeds 0 ... n-1 [-]
                minimum: 0
                maximum: 1000
                default: 10
      run:
        type: array
        description: the variants run, in this order (empty - all of them)
        items: {type: string}
        uniqueItems: true
        default: []
      variants:
        type: object
        description: name -> one reading of the paper; names are directory names under results/sensitivity/
        default: {default: {description: config.yaml as it stands, overrides: {}}}
        additionalProperties:
          type: object
          description: a variant
          additionalProperties: false
          required: [description]
          properties:
            description:
              type: string
              description: what the variant reads differently
              default: ""
            overrides:
              type: object
              description: overrides of the model sections (section -> key -> value), checked by vtdaf.model.params
              default: {}
            combine:
              type: array
              description: names of variants whose overrides this one merges (a combination)
              items: {type: string}
              minItems: 2
              uniqueItems: true
              default: []
            design:
              type: object
              description: design keys replaced for this variant only (e.g. fewer points for a costly one)
              default: {}
  site:
    type: object
    description: >-
      measured records of a line (rule site; not part of the default target): the configured speeds run over
      stretches of each record, their DAF samples and Gumbel fits against the predictor at each stretch's lambda
    additionalProperties: false
    default: {}
    properties:
      records:
        type: object
        description: name -> one measured record; names are directory names under results/site/
        default: {}
        propertyNames:
          pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$"
        additionalProperties:
          type: object
          description: a record
          additionalProperties: false
          required: [path]
          properties:
            path:
              type: string
              minLength: 1
              description: >-
                the record's CSV or Parquet file; a relative path is looked up in the working directory, then in the
                workflow's directory (where config.yaml is) [-]
            x_column:
              type: string
              description: column of the positions along the line [m]
              default: position_m
            z_column:
              type: string
              description: column of the vertical profile, in site.records.NAME.unit [mm or m]
              default: profile_mm
            second_z_column:
              type: [string, "null"]
              description: column of the other rail's profile, averaged with z_column; null - one rail [mm or m]
              default: null
            unit:
              type: string
              enum: [mm, m]
              description: unit of the profile columns [-]
              default: mm
            band_m:
              description: >-
                band of wavelengths the recording car measured, [short, long] [m]; null - none of its own (the
                config's spectrum band within four samples of the record)
              oneOf:
                - type: "null"
                - type: array
                  items: {type: number, exclusiveMinimum: 0}
                  minItems: 2
                  maxItems: 2
              default: null
            filter:
              type: boolean
              description: >-
                detrend and band-limit the record to the fit band (zero-phase Butterworth) before lambda is fitted and
                the car runs over it; false - the record as read (one already band-limited) [-]
              default: true
            recording_filter:
              type: string
              pattern: "^(none|butterworth:([1-9]|1[0-2]))$"
              description: >-
                what the recording car's own filter did inside band_m: none - flat (the record holds the band as it
                is); butterworth:N - a zero-phase Butterworth band-pass of order N at the band's edges [-]
              default: none
            short_record:
              description: >-
                a measured record of the short waves (rail-roughness trolley or corrugation analyser) used, with
                site.short_waves enabled, instead of the random part; null - none
              oneOf:
                - type: "null"
                - type: object
                  additionalProperties: false
                  required: [path, band_m]
                  properties:
                    path: {type: string, minLength: 1, description: "its CSV or Parquet file, looked up as path is [-]"}
                    band_m:
                      type: array
                      description: band of wavelengths it measured, [short, long] [m]
                      items: {type: number, exclusiveMinimum: 0}
                      minItems: 2
                      maxItems: 2
                    x_column: {type: string, default: position_m, description: "column of the positions [m]"}
                    z_column: {type: string, default: profile_mm, description: "column of the profile [unit]"}
                    unit: {type: string, enum: [mm, m], default: mm, description: "unit of the profile column [-]"}
              default: null
      short_waves:
        type: object
        description: >-
          completion of the records' short waves: the power the band-limiting filter took away below each
          record's band, added as random parts drawn by the model's own generator on the model's grid
          (vtdaf.inspection.short_waves); the waves longer than the band are never completed
        additionalProperties: false
        default: {}
        properties:
          enabled:
            type: boolean
            description: complete the records (false - run the records as measured) [-]
            default: false
          level:
            description: >-
              level of the added waves: octave (the lambda of the record's shortest octave about the stretch),
              whole (its whole band's lambda) or a lambda in [0, 1) [-]
            oneOf:
              - type: string
                enum: [octave, whole]
              - type: number
                minimum: 0
                exclusiveMaximum: 1
            default: octave
          realisations:
            type: integer
            description: random parts per stretch, each run at every speed (K >= 1) [-]
            minimum: 1
            default: 1
          seed:
            type: integer
            description: seed of the random parts (with the stretch and the realisation) [-]
            minimum: 0
            default: 0
      run:
        type: array
        description: the records run, in this order (empty - all of them) [-]
        items: {type: string}
        uniqueItems: true
        default: []
      speeds_kmh:
        type: array
        description: train speeds run over every stretch [km/h]; > 0, each once
        minItems: 1
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0, maximum: 1000}
        default: [250, 350]
      stretch_spacing_m:
        type: number
        description: distance between the starts of neighbouring stretches, from the record's first position [m]
        exclusiveMinimum: 0
        default: 500.0
      window_m:
        type: number
        description: length of record, centred on a stretch, over which its lambda is fitted [m]
        exclusiveMinimum: 0
        default: 1000.0
      p:
        type: number
        description: non-exceedance probability of the design DAFs [-]
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.95
      coefficients:
        type: string
        minLength: 1
        description: >-
          predictor coefficients the stretches are compared with: 'fitted' (this workflow's fit over the grid,
          results/tables/predictor_coefficients.parquet, which needs the whole grid), 'paper' (Eqs. 17-24 as
          printed) or a .parquet or .json file of coefficients [-]
        default: fitted
  calibration:
    type: object
    description: >-
      the calibration (rule calibration; not part of the default target): free model keys fitted to a site's
      measured statistics by weighted least squares on fixed seeds (vtdaf.calibration), written as a config overlay
    additionalProperties: false
    default: {}
    properties:
      targets:
        type: string
        minLength: 1
        description: >-
          CSV of measured statistics, one row each (vtdaf.calibration.targets: speed_kmh, lam or profile, quantity,
          position_m, value, sd); a relative path is looked up in the working directory, then in the workflow's
          directory (where config.yaml is) [-]
        default: examples/calibration/targets.csv
      free:
        type: array
        description: >-
          the keys fitted, each SECTION.KEY=LOW:HIGH (as vtdaf calibrate --free): a real-valued model key and its
          bounds in the key's unit, LOW < HIGH, both values the key allows [-]
        minItems: 1
        uniqueItems: true
        items: {type: string, minLength: 1}
        default: ["subgrade.stiffness_N_m2=1.0e8:3.0e8", "fastener.stiffness_N_m=2.0e7:6.0e7"]
      seeds:
        type: integer
        description: passages (irregularity seeds 0 ... N-1) of every target's speed and lambda, the same at every evaluation [-]
        minimum: 1
        maximum: 1000
        default: 3
      seed_sets:
        type: integer
        description: further disjoint sets of as many seeds run at the estimate, to show the seeds' share of the uncertainty [-]
        minimum: 0
        maximum: 100
        default: 0
      max_evaluations:
        type: integer
        description: most model evaluations of the optimiser (each runs every target's passages on every seed) [-]
        minimum: 1
        maximum: 10000
        default: 60
  validation:
    type: object
    description: >-
      the model beside the field columns of the paper's Table 4 (rule validation; not part of the default target):
      vehicles as one car and as a train over speeds, lambdas and seeds, their foundation response against each
      field line's range over its speeds (vtdaf.stats.field_validation)
    additionalProperties: false
    default: {}
    properties:
      vehicles:
        type: array
        description: vehicle presets by name (vtdaf.model.vehicles) [-]
        minItems: 1
        uniqueItems: true
        items: {type: string, minLength: 1}
        default: [crh380a_m2, crh2]
      cars:
        type: array
        description: train lengths run, in cars (1 is the paper's single car) [-]
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 1, maximum: 16}
        default: [1, 8]
      speeds_kmh:
        type: array
        description: train speeds [km/h]
        minItems: 1
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0}
        default: [50, 100, 150, 200, 250, 300, 350, 400]
      lams:
        type: array
        description: track-spectrum cumulative probabilities, 0 <= lambda < 1 [-]
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: 0, exclusiveMaximum: 1}
        default: [0.0, 0.632, 0.99]
      seeds:
        type: integer
        description: irregularity samples (seeds 0 ... N-1) per speed and lambda; one at lambda = 0 [-]
        minimum: 1
        maximum: 1000
        default: 5
      sample_fasteners:
        type: integer
        description: fasteners spread over the stretch whose time histories give the filtered statistics [-]
        minimum: 3
        maximum: 200
        default: 16
      instrument:
        type: object
        description: the field instrument's bandwidth, a causal Butterworth low-pass on velocity and acceleration
        additionalProperties: false
        default: {}
        properties:
          lowpass_Hz:
            type: number
            description: cut-off frequency (an assumption, the paper gives none; 80 Hz is the upper edge of the 1-80 Hz band of ISO 2631-2 and GB 10071-88) [Hz]
            exclusiveMinimum: 0
            default: 80.0
          order:
            type: integer
            description: filter order [-]
            minimum: 1
            maximum: 10
            default: 4
