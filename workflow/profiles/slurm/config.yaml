# Snakemake 7 profile: every run of a granshear sweep is one Slurm job (docs/cluster.md).
#   granshear sweep SWEEP.toml --profile slurm
# Start it on the login node inside tmux/screen, or as a Slurm job of its own (docs/cluster.md):
# snakemake stays up while the jobs run; the aggregate runs where it runs (localrules). The sweep
# directory, the granshear build and the repository must be on a file system shared with the
# compute nodes, and the compute nodes need snakemake 7 at the same interpreter path. Cores,
# memory, time, partition and account of each job come from the sweep file's [resources]
# (runs.csv); site options for every job (a QOS, constraints, a default partition or account):
# copy this directory, add them to `cluster` below and pass --profile <copy>.
cluster: >-
  slurm-submit.py
  --job-name=gs-{wildcards.id}
  --cpus-per-task={threads}
  --mem={resources.mem_mb}
  --time={resources.runtime}
  --output=logs/slurm/{wildcards.id}-%j.out
  {params.sbatch}
cluster-status: slurm-status.py   # alive per Slurm; then the run directory decides (and continues)
cluster-cancel: slurm-cancel.py   # Ctrl-C on snakemake cancels the submitted jobs (checkpoints)
jobs: 200                         # at most this many jobs queued or running at once: keep it
                                  # below the site's per-user limit (sacctmgr show qos: MaxSubmitJobs)
max-jobs-per-second: 5
max-status-checks-per-second: 1
latency-wait: 120                 # shared file systems can show outputs late
restart-times: 3                  # a failed job (node failure, out of memory, scancel) is
                                  # resubmitted and resumes; a run that needs more than one job
                                  # length continues without spending these (slurm-status.py)
keep-going: true
rerun-incomplete: true
rerun-triggers: [mtime, input]
local-cores: 1
printshellcmds: true
