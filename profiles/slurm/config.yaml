# SLURM profile: snakemake --profile profiles/slurm --configfile config/paper.yaml
# Needs snakemake-executor-plugin-slurm (in requirements.lock). Snakemake itself runs on the login
# node and submits jobs; each job runs the same .venv and yade, so both must be on the compute nodes.
executor: slurm             # submit every job with sbatch
jobs: 200                   # at most this many SLURM jobs queued or running at once
latency-wait: 60            # compute nodes see the shared file system late
rerun-incomplete: true      # after a killed run, redo the incomplete outputs, keep the finished ones
keep-going: true            # a failed seed does not stop the others
show-failed-logs: true      # print the log of a failed job
slurm-status-command: squeue  # without an accounting database sacct never sees jobs finish;
                              # squeue does (needs MinJobAge in slurm.conf longer than a status check)
slurm-init-seconds-before-status-checks: 20  # do not poll before the first jobs can have started
slurm-array-jobs: simulate,extract  # thousands of short YADE/extract jobs go in as arrays:
                                    # one sbatch per batch of tasks instead of one per seed
slurm-array-limit: 1000     # tasks per array submission
slurm-no-account: true      # most sites infer the account; set slurm_account below if yours does not
default-resources:
  runtime: 30               # minutes; overridden per rule below
  mem_mb: 1000              # per job
  cpus_per_task: 1          # every rule is single-threaded
set-resources:
  simulate:                 # one YADE packing: N = 5000 takes about a minute here, 50 000 far longer
    runtime: 120
    mem_mb: 2000
  gather:                   # streams the extracts: memory does not grow with the ensemble
    runtime: 60
    mem_mb: 2000
