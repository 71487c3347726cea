# Local execution defaults (picked up as the workflow profile).  Threads and memory of the rules live in
# the rules and can be overridden here or with --set-threads / --set-resources; never in config.yaml.
# No `cores:` here: Snakemake also reads this profile under --profile profiles/slurm, where a grouped cluster
# job would ask for that many CPUs; give -j2 (as the README does) for a local run.
printshellcmds: true
rerun-incomplete: true
show-failed-logs: true
# The greedy scheduler: the ILP one starts a CBC solver process at every round (once per finished job), 15-39 s
# of CPU over the paper's grid on two cores, for the same jobs (docs/benchmarks.md, "The full grid").
scheduler: greedy
