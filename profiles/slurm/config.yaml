# The workflow on a Slurm cluster:  snakemake --profile profiles/slurm
# (snakemake-executor-plugin-slurm, pinned in environment.txt).  profiles/default is still read as the
# workflow profile and wins key by key, so it sets no `cores:` (that is the CPUs a grouped cluster job asks
# for, below); the number of jobs in the queue is `jobs`.
# Resources live here, not in the rules: every figure below was measured with tests/slurm/measure.py on
# the project's 2-core machine (docs/benchmarks.md, "Slurm").  For your site, edit the three marked lines.
executor: slurm
# CPUs a grouped cluster job asks for: the plugin runs a group's jobs one at a time, each on one thread.
cores: 1
# Jobs queued or running at once (the paper's grid makes 6 cluster jobs, see groups).
jobs: 100
# Output files written on a compute node can take a while to show on the submit host's shared file system.
latency-wait: 60

# --- site settings --------------------------------------------------------------------------------------
# SITE 1, the account: delete `slurm-no-account` and set `slurm_account` in default-resources below when
# your cluster charges jobs to an account (most do; sbatch then fails without one).
slurm-no-account: true
# SITE 2, the status command: `squeue` needs no accounting database, but only sees jobs that ended less
# than MinJobAge ago (`scontrol show config | grep MinJobAge`); the plugin itself switches back to sacct (when
# installed) if MinJobAge < 3 x the first status-check delay below.  On a site with slurmdbd, `sacct` is the safer choice.
# Never leave sacct on a cluster without accounting storage: it then answers nothing and the run waits
# forever.
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 40

default-resources:
  # SITE 3, the partition (and account): uncomment and name yours; without it the cluster's default
  # partition is used.
  # slurm_partition: "normal"
  # slurm_account: "myproject"
  # Every job here is one Python process of at most 300 MB peak RSS (measured, all rules but those in
  # set-resources; Fig. 5 and the three diagnosis jobs 218-275 MB on the paper's grid since 2026-12-15) plus
  # the job's own Snakemake, about 170 MB for the sbatch step and again for the srun step: 800 MB leaves a
  # margin of a fifth.
  mem_mb: 800
  # The longest job without a runtime below took 8 s (fig05_longitudinal; 2 s since 2026-12-15, the
  # diagnosis's three jobs 2-6 s); runtime is in minutes and is sbatch's
  # --time, a hard limit, so it is kept well above what was measured.  A group asks for the sum over its
  # jobs (as layered on its CPUs), so a generous per-rule figure makes a long --time for a short job.
  runtime: 5

set-resources:
  # One scenario's dynamic run on the prepared model (no scipy solvers, no pandas): at most ~340 MB peak RSS,
  # 1-2 s wall, the 5 km/h runs ~15-25 s, on the paper's grid; the defaults above cover it.
  # The model stage (track build, stable step, static start) and the exact quasi-static solve: <= 330 MB, 2 s.
  model:
    mem_mb: 800
  reference:
    mem_mb: 800
  # The block bootstrap over all scenarios: 229 MB, 27 s with one seed; it grows with `realisations`.
  scatter:
    runtime: 30
  # One (variant, λ, seed) of `snakemake sensitivity`: model build, σ0 and the design speeds of a sample;
  # 356-389 MB, 7.5-8.3 s (52 s at the characteristic point, which has more speeds), paper's track.
  sensitivity_run:
    mem_mb: 1000
    runtime: 5
  # `snakemake site`: one speed over one stretch of a record on the prepared model (pandas and scipy imported
  # for its DAF table): 254-258 MB, 1.6-3.5 s, 0.6-1.3 s of it time stepping, at 250 and 350 km/h on the
  # paper's track; the defaults cover it, but a group of them asks for the sum of their runtimes, so 2 minutes.
  site_dynamics:
    runtime: 2
  site_reference:
    runtime: 2
  # A record read, band-limited and cut into stretches, λ fitted on each: 183 MB, 1.2 s for the 3 km example
  # (it grows with the record's length: reading, one filter over it, a periodogram per stretch).
  site_stretches:
    runtime: 5
  # `snakemake calibration`: one long job, every model evaluation a model build and every target's passages (each
  # (speed, λ) on every seed; a record once): 382 MB peak, 23 s for the shipped example (17 evaluations of 2
  # passages over the record, paper's track, 2026-12-15).  Targets on generated profiles cost more: at 2 speeds
  # and 3 seeds an evaluation runs 6 passages, 2.9 s, and a step of the optimiser takes about 3 evaluations for 2
  # free keys (max_evaluations steps at most).  60 minutes covers the default max_evaluations (60) of such a
  # calibration; raise it with more targets, seeds or free keys.
  calibrate:
    mem_mb: 1000
    runtime: 60

# Every rule is single-threaded (numba kernels without prange; mean load of a dynamics job <= 1 core).
set-threads:
  model: 1
  irregularity: 1
  dynamics: 1
  dynamics_monitored: 1
  daf: 1
  fit: 1
  sensitivity_run: 1
  site_stretches: 1
  site_reference: 1
  site_dynamics: 1
  site_fit: 1
  site_summary: 1
  fig_site: 1
  # the optimiser evaluates the model point by point: one thread
  calibrate: 1
  fig_calibration: 1

# --- grouping ---------------------------------------------------------------------------------------------
# A cluster job costs its queueing, the Snakemake start-up inside the job (parsing the workflow and
# importing vtdaf twice, in the sbatch and the srun step: about 4 s) and a status poll to be seen as done
# (up to 20 s here; docs/benchmarks.md), more than most jobs here run; inside a group each job still pays
# 1.5-2 s of srun and Snakemake start.  So the jobs of one irregularity sample (irregularity -> its 11
# scenarios' dynamics -> daf -> fit) form one group, and `group-components` puts several samples into one
# cluster job.  The prepared model and the reference σ0 stay outside: every sample's dynamics and daf need
# them, so grouping them with a sample would join all samples into one component; the two are one cluster
# job of their own (group prep).
groups:
  model: prep
  reference: prep
  irregularity: sim
  dynamics: sim
  dynamics_monitored: sim
  daf: sim
  fit: sim
  sensitivity_run: sens
  # The study stage: seconds-long jobs over the whole grid, all in one cluster job.
  combine_fits: study
  scatter: study
  normalisation: study
  residuals: study
  predictions: study
  conditional: study
  influence_length: study
  table7: study
  paper_comparison: study
  fig02_psd: study
  fig03_profiles: study
  fig04_histories: study
  fig05_longitudinal: study
  fig06_daf_map: study
  fig07_histogram: study
  fig08_09_contours: study
  fig10_parameters_speed: study
  fig11_indices_speed: study
  fig12_lambda: study
  fig13_cdfs: study
  design_vs_empirical: study
  sensitivity_combine: study
  sensitivity_figure: study
  surface_fidelity: study
  fig_surface_speed: study
  diagnosis: study
  diagnosis_spectra: study
  fig_diagnosis: study
  daf_wavelengths: study
  fig_daf_wavelengths: study
  # `snakemake site`: the runs over a record's stretches in batches (each run, with its reference run where
  # daf.reference is run_5kmh, is a component of its own), and a record's fits, comparison and figure in one
  # job.  The stretches' checkpoint stays a cluster job of its own: the jobs after it are known only once it
  # has run.
  site_reference: site_runs
  site_dynamics: site_runs
  site_fit: site_study
  site_summary: site_study
  fig_site: site_study
  # `snakemake calibration`: the calibration and its figure in one cluster job.  `calibrated_grid` is a local rule
  # (it starts a nested Snakemake of the whole grid, which would run on the submit host with this profile's one
  # core): on a cluster, run the grid under the overlay with this profile instead,
  #   snakemake --profile profiles/slurm --directory results/calibration/grid --configfile results/calibration/overlay.yaml
  calibrate: calib
  fig_calibration: calib

group-components:
  # the model and the reference: two components, one cluster job
  prep: 2
  # 3 samples a cluster job: the paper's 12 λ run as 4 jobs of about 3-4 min each (the plugin runs the
  # 42 jobs of a group one after another, each paying 1.5-2 s of srun and Snakemake start).
  sim: 3
  # 175 sensitivity runs of 8 s (a few of 52 s): 25 to a job, 7 jobs of about 4-5 min.
  sens: 25
  # every component of the study stage (the figures of single runs are components of their own)
  study: 100
  # 20 stretch runs of 2-4 s a cluster job (the example record's 12 runs: one job); every record's study in one
  site_runs: 20
  site_study: 100
