# Snakemake 7 profile: every run of a granshear sweep is one Slurm job.
#   granshear sweep SWEEP.toml --profile slurm
# Start it on the login node (inside tmux/screen: snakemake stays up while the jobs run); the
# aggregate runs there too (localrules). The sweep directory, the granshear build and the
# repository must be on a file system shared with the compute nodes. Cores, memory and time of
# each job come from the [resources] of the sweep file (runs.csv: cores, mem_mb, runtime_min).
# Site options (partition, account, QOS): copy this directory, add them to `cluster` below and
# pass --profile <copy>; see docs/cluster.md.
cluster: >-
  sbatch --parsable
  --job-name=gs-{wildcards.id}
  --cpus-per-task={threads}
  --mem={resources.mem_mb}
  --time={resources.runtime}
  --output=logs/slurm/{wildcards.id}-%j.out
cluster-status: slurm-status.py   # sacct: tells snakemake about TIMEOUT, NODE_FAIL, ... too
cluster-cancel: scancel           # Ctrl-C on snakemake cancels the submitted jobs
jobs: 200                         # at most this many jobs queued or running at once
max-jobs-per-second: 5
max-status-checks-per-second: 1
latency-wait: 120                 # shared file systems can show outputs late
restart-times: 3                  # a job that failed (time limit, node failure) is resubmitted; it resumes
keep-going: true
rerun-incomplete: true
rerun-triggers: [mtime, input]
local-cores: 1
printshellcmds: true
