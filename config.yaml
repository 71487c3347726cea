# vtdaf configuration: the case of the paper, "Stochastic analysis of dynamic stress amplification factors for
# slab track foundations" (Tables 1-3 and Sec. 4.2).
# SI units throughout; each key's name ends in its unit and its comment says what it is.
# Values the paper does not give are marked with their source (see docs/model.md).
# Override one value on the command line with: vtdaf scenario ... --set section.key=value

# --- the scenario grid of the workflow (paper Sec. 4.2: 11 speeds x 12 lambda = 132 scenarios) ---
grid:
  speeds_kmh: [5, 50, 100, 150, 200, 250, 300, 350, 400, 450, 500]   # train speeds [km/h]
  lams: [0.0, 0.10, 0.25, 0.50, 0.60, 0.632, 0.70, 0.75, 0.80, 0.90, 0.95, 0.99]   # track-spectrum cumulative probability [-]
realisations: 1   # irregularity samples per (v, lambda): seeds 0 ... N-1
output:
  histories: needed   # monitored time histories: 'needed' (the samples a figure or the diagnosis reads) or 'all' (every scenario)

vehicle:
  preset: crh380a_m2   # vehicle by name (vtdaf.model.vehicles; one of: crh380a_m2 (paper Table 1), crh2, crh3): sets the keys below
  # The preset's values (crh380a_m2, the paper's car); uncomment a key to override the preset.  They stay
  # comments because snakemake --configfile merges sections key by key: an active key here would override
  # the preset an overlay names (vehicle: {preset: crh2}).
  # car_body_mass_kg: 42934.0   # Car body mass including 8 t live load (Table 1 M_c)
  # car_body_pitch_inertia_kg_m2: 1.7118e+06   # Car body pitch moment of inertia (Table 1 J_c)
  # bogie_mass_kg: 3300.0   # Bogie frame mass (Table 1 M_t)
  # bogie_pitch_inertia_kg_m2: 1807.0   # Bogie pitch moment of inertia (Table 1 J_t)
  # wheelset_mass_kg: 1780.0   # Wheelset mass (Table 1 M_w)
  # primary_stiffness_N_m: 1.176e+06   # Primary suspension stiffness per axle box (Table 1 K_pz) [paper prints 1.176e5]
  # primary_damping_N_s_m: 10000.0   # Primary suspension damping per axle box (Table 1 C_pz)
  # secondary_stiffness_N_m: 240000   # Secondary suspension stiffness per air spring (Table 1 K_sz)
  # secondary_damping_N_s_m: 20000.0   # Secondary suspension damping per air spring (Table 1 C_sz)
  # bogie_half_distance_m: 8.75   # Half distance between bogie centres (Table 1 L_c)
  # wheelset_half_distance_m: 1.25   # Half wheelbase of a bogie (Table 1 L_t)
  # static_axle_load_N: 138900   # Static axle load (Table 1 P_0); checked against the masses
  # wheel_radius_m: 0.43   # Wheel rolling radius (Table 1 R)
  # car_length_m: 25.0   # Car length over couplers: the pitch of the cars in a train

train:
  cars: 1   # Cars in the train, each with its own body and bogies, coupled at car_length_m pitch; 1 is the paper's single car

rail:
  elastic_modulus_Pa: 2.059e+11   # Rail Young's modulus (Table 2 E_r)
  second_moment_m4: 3.217e-05   # Rail second moment of area (Table 2 I_r)
  mass_per_length_kg_m: 60.64   # Rail mass per unit length (Table 2 m_r)

fastener:
  stiffness_N_m: 3.75e+07   # Fastener (rail pad) stiffness per rail seat (Table 2 K_p)
  damping_N_s_m: 36250.0   # Fastener damping per rail seat (Table 2 C_p)
  spacing_m: 0.63   # Fastener spacing (Table 2 l_s)

slab:
  length_m: 5.6   # Track slab length (Table 2 L_s)
  pitch_m: 5.67   # Slab-to-slab pitch: length plus joint gap (54 slabs over 306.18 m)
  width_m: 2.5   # Track slab width (Table 2 B_s)
  height_m: 0.3   # Track slab height (Table 2 H_s)
  density_kg_m3: 2600.0   # Track slab density (Table 2 rho_s)
  elastic_modulus_Pa: 3.6e+10   # Track slab Young's modulus (not in the paper; C60, GB 50010)

scc:
  stiffness_N_m2: 1.25e+09   # SCC layer stiffness per metre of track (Table 2 k_f)
  damping_N_s_m2: 83000.0   # SCC layer damping per metre of track (Table 2 c_f)

base:
  length_m: 16.99   # Concrete base length (Table 2 L_b)
  pitch_m: 17.01   # Base-to-base pitch: length plus joint gap (18 bases over 306.18 m)
  width_m: 3.1   # Concrete base width (Table 2 B_b)
  height_m: 0.3   # Concrete base height (Table 2 H_b)
  density_kg_m3: 2500.0   # Concrete base density (Table 2 rho_b)
  elastic_modulus_Pa: 3.25e+10   # Concrete base Young's modulus (not in the paper; C40, GB 50010)

subgrade:
  stiffness_N_m2: 1.7e+08   # Subgrade (roadbed) stiffness per metre of track (Table 2 k_s)
  damping_N_s_m2: 150000   # Subgrade damping per metre of track (Table 2 c_s)

track:
  n_slabs: 54   # Number of track slabs (306.18 m of track)
  slabs_per_base: 3   # Slabs carried by one concrete base (3 x 5.67 m = 17.01 m)
  fasteners_per_slab: 9   # Fasteners on one slab (9 x 0.63 m = 5.67 m)
  layer_values: per_rail   # Whether Table 2's SCC/subgrade values are already per rail (the one-rail model's values) or for the whole track (halved for one rail) (one of: per_rail, whole_track)
  base_continuity: jointed   # Concrete bases jointed at their gaps (the paper's 16.99 m bases) or one continuous base (one of: jointed, continuous)
  slab_continuity: jointed   # Track slabs jointed (the paper's 5.6 m slabs) or one continuous slab (a test variant) (one of: jointed, continuous)

contact:
  hertz_formula: conical   # Wheel profile used for the Hertz constant G (Zhai) (one of: conical, worn, value)
  hertz_G_m_N23: 5.0e-08   # Hertz constant G, used only when hertz_formula is 'value'

irregularity:
  spectrum: table3   # Mean irregularity spectrum by name (vtdaf.model.spectra; table3: paper Table 3, TB/T 3352) (one of: table3)
  psd_sided: one   # Table 3 PSD read as one-sided (TB/T 3352 convention) or two-sided (one of: one, two)
  psd_unit: mm2   # Unit of Table 3's PSD values: mm^2/(1/m) (TB/T 3352) or m^2/(1/m) (one of: mm2, m2)
  wavelength_min_m: 0.0   # Shortest irregularity wavelength; 0: Table 3's last segment open, down to the 4 samples per wavelength the sampling carries (0.1 m) [the text gives 2 m for its Fig. 3: overlays/band_2_200m.yaml]
  wavelength_max_m: 200.0   # Longest irregularity wavelength (paper Sec. 2.2.2)
  dx_m: 0.025   # Sampling step of the generated profile along the track
  spectrum_statistic: mean   # Which statistic of the periodograms Table 3 is: the mean (as the paper titles it) or the median (mean = Table 3 / ln 2) (one of: mean, median)
  coefficients: gaussian   # Fourier coefficients of the generated profile: complex Gaussian (periodogram scatters as chi2_2/2, paper Eq. 6) or the spectrum's own amplitude with a random phase (one of: gaussian, random_phase)
  generation_length_m: 0.0   # Least length of the profile generated as one period (rounded up to a power of two of samples), of which the track's length is used; 0: the track length

solver:
  dt_s: 0.0001   # Time step of Zhai's explicit method
  run_length_m: 220.0   # Distance run by the leading wheelset (paper Sec. 2.1)
  start_offset_m: 43.09   # Position of the leading wheelset at t = 0, from the track start; (306.18 - 220) / 2 centres the run
  rail_modes: 0   # Rail modes (sine modes of the simply supported rail); 0 means one per fastener (486 on the paper's track), the most the fastener transform resolves
  slab_modes: 10   # Free-free slab modes kept, the two rigid-body modes included
  base_modes: 18   # Free-free base modes kept, the two rigid-body modes included
  fe_element_length_m: 0.1   # Element length of the beam FE mesh that yields slab and base modes
  continuous_base_shapes: sine   # Mode shapes of a continuous base: sine modes of a beam simply supported at the track ends (any track length), or free-free FE modes (solver.base_modes of them; short tracks only) (one of: sine, free_free_fe)
  continuous_base_modes: 0   # Sine modes of a continuous base; 0 means down to the wavelength (4 EI_b / k_s)^(1/4) of the base on the subgrade (480 on the paper's track)
  monitored_fasteners: [-1]   # Fasteners whose histories are stored; -1 means the one nearest mid-run, others are indices
  max_history_samples: 20000   # Upper bound on stored history samples (stride chosen from it)
  active_window_m: 40.0   # Half length of the moving stretch of slabs and bases that is integrated (0: all of them)
  ramp_length_m: 0.0   # Length over which the irregularity is faded in from the start (0: the car starts in static equilibrium on the irregular rail)
  low_speed_method: explicit   # Method of the runs at or below solver.low_speed_max_kmh: the explicit coupled kernel, or the car on a quasi-static track (vtdaf.model.low_speed; exact on a smooth rail, not on an irregular one at 5 km/h) (one of: explicit, quasi_static_track)
  low_speed_max_kmh: 5.0   # Runs at or below this speed use solver.low_speed_method and solver.low_speed_explicit_dt_s (the paper's 5 km/h runs)
  low_speed_dt_s: 0.001   # Time step of the car on the quasi-static track (solver.low_speed_method = quasi_static_track), chosen for accuracy
  low_speed_explicit_dt_s: 2.3e-4   # Time step of the explicit runs at or below solver.low_speed_max_kmh; 0: solver.dt_s (the reference, 1e-4 s) [not in the paper: with solver.low_speed_mass_scaling_Hz = 600, 2.3e-4 s moves the 5 km/h DAF by <= 8.0e-6 on the paper grid, docs/benchmarks.md]
  low_speed_mass_scaling_Hz: 600.0   # Track modes above this own frequency are made heavier to vibrate at it in the explicit runs at or below solver.low_speed_max_kmh (selective mass scaling, vtdaf.model.mass_scaling); 0: none (the reference) [not in the paper]

daf:
  reference: quasi_static   # How sigma_0 of Eq. 11 is obtained (one of: quasi_static, run_5kmh)
  reference_speed_kmh: 5.0   # Speed of the reference run when reference is run_5kmh
  sigma0: per_fastener   # sigma_0 of Eq. 11 under each fastener and bogie, or one value for the line (the mean over the DAF stretch) (one of: per_fastener, line)
  end_margin_m: 0.0   # Extra margin inside the stretch fully passed by the car from which DAF samples are taken

inspection:
  statistic: mean_peak   # Statistic of the samples' peak |measure| set equal to a management value (one of: mean_peak, median_peak)
  sample_length_m: 1000.0   # Track length over which the peak of a measure is taken (one kilometre, the unit over which inspection exceedances are counted)
  samples: 20   # Irregularity samples whose peaks make the statistic
  dx_m: 0.25   # Sampling step of the inspection samples (chords and point spacings of Table 7 are multiples of it)

# --- figures (stage 8); the scenarios they show default as workflow/schemas/config.schema.yaml says ---
figures:
  formats: [png]   # files of every figure under results/figures/: png (required, the report shows it), and pdf and/or svg beside it

# --- sensitivity study (snakemake -j2 sensitivity; not part of `all`): the paper's characteristic values
# under each reading of the paper a reader could take, one option at a time against the default, and a
# few combinations.  Overrides are of the model sections above; a variant's `design` replaces keys of the
# design for that variant only (none does now: every reading runs the whole design, judged on the surface).
sensitivity:
  design:
    speeds_kmh: [100, 150, 200, 250, 300, 350, 400, 500]   # train speeds [km/h]
    lams: [0.0, 0.632, 0.99]   # track-spectrum cumulative probabilities [-]
    seeds: 3   # irregularity samples at every speed, for lam > 0 [-]
    seeds_at_lam0: 1   # samples on the smooth rail, where the seed does not matter [-]
    extra_seeds:
      points: [[400, 0.632], [400, 0.99]]   # (v [km/h], lam [-]) run with more samples
      n: 10   # samples at those points [-]
  run: [default, band_2_200m, band_1.5_120m, random_phase, generation_length_4096m, median_spectrum, psd_two_sided,
        layers_whole_track, primary_printed, hertz_worn, concrete_moduli_low, reference_run_5kmh, base_continuous]
  variants:
    default:
      description: config.yaml as it stands
      overrides: {}
    band_2_200m:
      description: irregularity band 2-200 m, as the text gives it for the samples of its Fig. 3 (Table 3 cut at 0.5 1/m)
      overrides: {irregularity: {wavelength_min_m: 2.0}}
    band_1.5_120m:
      description: irregularity band 1.5-120 m, the band in which TB/T 3352-2014 measures and manages vertical profile (its Annex C.2, from an excerpt of the standard)
      overrides: {irregularity: {wavelength_min_m: 1.5, wavelength_max_m: 120.0}}
    random_phase:
      description: IFTM with the spectrum's own amplitudes and random phases (every ordinate carries its target energy) instead of Gaussian coefficients
      overrides: {irregularity: {coefficients: random_phase}}
    generation_length_4096m:
      description: profile generated as one period of at least 4096 m (6553.6 m, 2^18 samples; ordinates 16 times closer) of which the track's 306 m are used
      overrides: {irregularity: {generation_length_m: 4096.0}}
    median_spectrum:
      description: Table 3 read as the median spectrum (mean = Table 3 / ln 2, Liu, Li and Wang 2014); the paper titles it the mean, so an overlay only
      overrides: {irregularity: {spectrum_statistic: median}}
    primary_printed:
      description: primary stiffness as printed in Table 1 (1.176e5 N/m)
      overrides: {vehicle: {primary_stiffness_N_m: 1.176e+05}}
    layers_whole_track:
      description: Table 2's SCC and subgrade values for the whole track, halved per rail
      overrides: {track: {layer_values: whole_track}}
    psd_two_sided:
      description: Table 3's PSD read as two-sided
      overrides: {irregularity: {psd_sided: two}}
    hertz_worn:
      description: Hertz constant of a worn wheel profile
      overrides: {contact: {hertz_formula: worn}}
    concrete_moduli_low:
      description: lower concrete moduli (slab C50 3.25e10 Pa, base C30 3.0e10 Pa)
      overrides: {slab: {elastic_modulus_Pa: 3.25e+10}, base: {elastic_modulus_Pa: 3.0e+10}}
    reference_run_5kmh:
      description: sigma_0 from a 5 km/h run over the same profile (the paper's sigma_5); each job pays a 5 km/h run
      overrides: {daf: {reference: run_5kmh}}
    base_continuous:
      description: one continuous concrete base under the whole track (480 sine modes) instead of 18 jointed bases; active window 60 m, as flexural waves run along the one base (peaks within 9e-5 of integrating every slab)
      overrides: {track: {base_continuity: continuous}, solver: {active_window_m: 60.0}}
    layers_whole_track+psd_two_sided:
      description: whole-track layer values and a two-sided PSD
      combine: [layers_whole_track, psd_two_sided]
    psd_two_sided+primary_printed:
      description: a two-sided PSD and the printed primary stiffness
      combine: [psd_two_sided, primary_printed]

# --- your own line (snakemake -j2 site; not part of `all`): measured records of a line, each cut into stretches
# as long as the model's track (one every stretch_spacing_m from the record's start, each wholly inside it);
# every speed runs over every stretch, and the DAF sample's design value is set beside the predictor
# phi(v, lambda, p) of Eq. 25 at the stretch's lambda (fitted on window_m of record about the stretch).
# Results under results/site/<record>/ (the guide, docs/guide/measured-line.md).
site:
  records:   # name -> one record; the name is its directory under results/site/
    example_line:
      path: examples/site/example_record.csv   # CSV or Parquet; relative: from the working directory, else from here (examples/site/make_record.py wrote this one)
      x_column: position_m   # column of the positions along the line [m]
      z_column: profile_mm   # column of the vertical profile (longitudinal level) [unit]
      unit: mm   # unit of the profile column (one of: mm, m)
      band_m: null   # band the recording car measured, [short, long] [m]; null: none (the spectrum's band down to 4 samples of the record)
      filter: true   # detrend and band-limit the record to the fit band before lambda is fitted and the car runs over it; false: as read
      recording_filter: none   # what the recording car's own filter did inside band_m: none (flat) or butterworth:N (zero-phase, order N, at the band's edges)
      short_record: null   # a measured record of the short waves (rail-roughness trolley), {path: FILE, band_m: [short, long]}, used instead of the random part when short_waves is enabled
  run: []   # the records run (empty: all of site.records)
  speeds_kmh: [250, 350]   # train speeds run over every stretch [km/h]
  stretch_spacing_m: 500.0   # distance between the starts of neighbouring stretches [m]
  window_m: 1000.0   # length of record, centred on a stretch, over which its lambda is fitted [m]
  p: 0.95   # non-exceedance probability of the design DAFs [-]
  coefficients: fitted   # predictor compared with: fitted (this workflow's, from the whole grid), paper (Eqs. 17-24 as printed) or a .parquet/.json file
  short_waves:   # the short waves a record lacks, added below its band (vtdaf.inspection.short_waves; docs/model.md)
    enabled: false   # true: every stretch completed `realisations` times; false: the records as measured
    level: octave   # level of the added waves: octave (the record's shortest octave about the stretch), whole (its whole band's) or a lambda in [0, 1)
    realisations: 1   # random parts per stretch, each run at every speed [-]
    seed: 0   # seed of the random parts (with the stretch and the realisation) [-]

# --- calibration (snakemake -j2 calibration; not part of `all`): the free keys fitted to a site's measured
# statistics (the targets file) by weighted least squares on fixed seeds, with standard errors; the fitted
# values as a config overlay under results/calibration/ (the guide, docs/guide/calibration.md).  The
# shipped targets are SYNTHETIC (examples/calibration/make_targets.py: made by vtdaf at known values of these
# two keys); vtdaf ships no overlay fitted to the paper's printed results.
calibration:
  targets: examples/calibration/targets.csv   # CSV of measured statistics (vtdaf.calibration.targets); relative: from the working directory, else from here
  free: ["subgrade.stiffness_N_m2=1.0e8:3.0e8", "fastener.stiffness_N_m=2.0e7:6.0e7"]   # keys fitted, SECTION.KEY=LOW:HIGH in the key's unit (as vtdaf calibrate --free)
  seeds: 3   # passages (irregularity seeds 0 ... N-1) of every target, the same at every evaluation [-]
  seed_sets: 0   # further disjoint seed sets run at the estimate, for the seeds' share of the uncertainty [-]
  max_evaluations: 60   # most model evaluations of the optimiser [-]

# --- the model beside the field columns of the paper's Table 4 (snakemake -j2 validation; not part of `all`) ---
validation:
  vehicles: [crh380a_m2, crh2]   # vehicle presets (vtdaf.model.vehicles): the paper's car and the test trains' CRH-2
  cars: [1, 8]   # each as one car (the paper's model) and as a train (8 cars: CRH-2A's and CRH380A's length)
  speeds_kmh: [50, 100, 150, 200, 250, 300, 350, 400]   # speeds within the lines' ranges (74-424, 45-389, 150-360 km/h) [km/h]
  lams: [0.0, 0.632, 0.99]   # the mean spectrum (0.632) and the ends of the range the predictor covers [-]
  seeds: 5   # irregularity samples (seeds 0 ... N-1) per speed and lambda; one at lambda = 0 (no irregularity) [-]
  sample_fasteners: 16   # fasteners spread over the stretch whose histories give the filtered statistics [-]
  instrument:   # the field instrument's bandwidth, applied to velocity and acceleration (vtdaf.stats.field_validation)
    lowpass_Hz: 80.0   # causal Butterworth low-pass cut-off: the upper edge of the 1-80 Hz band of ISO 2631-2 and GB 10071-88 (an assumption: the paper gives no bandwidth) [Hz]
    order: 4   # the low-pass filter's order [-]
