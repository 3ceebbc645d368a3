# Local runs: picked up by a plain `snakemake` at the repository root (no flag needed);
# `--workflow-profile none` turns it off. The cluster profile is profiles/slurm.
cores: 2
keep-going: true            # a failed run does not stop the others
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
default-resources:
  mem_mb: 1000
  runtime: 30
