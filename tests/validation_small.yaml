# A small validation for tests/test_field_validation.py: overrides of config.yaml.  A 26 m run (its track made by
# train_track for one car and for two), one speed, one lambda, two seeds and five sampled fasteners, so that
# `snakemake -j2 validation` takes seconds.
solver:
  run_length_m: 26.0
validation:
  vehicles: [crh380a_m2, crh2]
  cars: [1, 2]
  speeds_kmh: [300]
  lams: [0.632]
  seeds: 2
  sample_fasteners: 5
