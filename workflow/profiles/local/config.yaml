# Snakemake 7 profile for granshear sweeps on one machine:
#   granshear sweep SWEEP.toml --profile local [--cores N]
# (`granshear sweep` without --profile uses the same settings; --cores on the command line wins
# over the value here.) Every run is one single-threaded `granshear run` job.
cores: all
keep-going: true          # one failed run does not stop the others
rerun-incomplete: true    # a job cut off mid-way is redone (run_one.sh resumes / skips it)
rerun-triggers: [mtime, input]
printshellcmds: false
