# SLURM profile (snakemake-executor-plugin-slurm 2.8, in requirements.lock):
#   .venv/bin/snakemake --profile profiles/slurm --configfile config/paper.yaml
# (The workstation profile is profiles/workstation, not profiles/default: Snakemake would load a
# profiles/default by itself as the "workflow profile" and let its keys override these.)
# Snakemake itself runs on the login node and submits jobs; each job runs the same .venv and yade, so
# both must be on the compute nodes (shared file system).
executor: slurm             # submit every job with sbatch
jobs: 200                   # at most this many SLURM jobs queued or running at once
latency-wait: 60            # compute nodes see the shared file system late
rerun-incomplete: true      # after a killed run, redo the incomplete outputs, keep the finished ones
keep-going: true            # a failed seed does not stop the others
show-failed-logs: true      # print the log of a failed job
slurm-status-command: squeue  # without an accounting database sacct never sees jobs finish; squeue
                              # does while slurmctld keeps finished jobs (MinJobAge in slurm.conf).
                              # The plugin switches to sacct by itself if MinJobAge < 3 x the
                              # initial status-check wait below (60 s)
slurm-init-seconds-before-status-checks: 20  # do not poll before the first jobs can have started
groups:                     # a packing's simulate and its seconds-long extract run in one cluster job
  - simulate=packing        # (Snakemake's job groups: one job per seed instead of two, half the jobs
  - extract=packing         # the scheduler sees). A group job cannot be an array task (plugin 2.8)
  - vtk=packing             # the VTK files of a chosen seed join its packing's job (seconds)
  - simulate_snapshots=packing  # a snapshot seed's run (simulate, with its frames) likewise
group-components:           # connected simulate -> extract pairs per group job: 1 = one packing per
  - packing=1               # job; raise it (e.g. packing=8) to bundle packings into one job of up to that many cores
slurm-array-jobs: deposit   # the Case 2 depositions (shared by the scenes of one) go in as arrays:
                            # one sbatch per batch of ready tasks instead of one per seed
slurm-array-limit: 1000     # tasks per array submission (the plugin also caps it at MaxArraySize-1)
slurm-no-account: true      # submit without -A. Plugin 2.8 ignores this flag (it guesses an account
                            # with sacct and submits without one if that fails); if your site needs
                            # one, add slurm_account: <name> under default-resources
default-resources:
  runtime: 30               # minutes; simulate's comes from the config (yade.runtime_minutes)
  mem_mb: 1000              # per job; simulate's comes from the config (yade.mem_mb)
                            # CPUs per job: each rule's `threads` (all 1), which the plugin passes
                            # as --cpus-per-task
# Only simulate, extract, deposit, gather_grains and correlate_scene are submitted; every other rule
# runs in seconds where Snakemake runs, on the login node (the Snakefile's `localrules:`), so
# gather (it streams the extracts: its memory does not grow with the ensemble) needs no limits here.
