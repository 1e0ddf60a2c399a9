# Overlay for tests/test_slurm.py, layered on the real cluster profile (a later --profile overrides an
# earlier one key by key, so everything not set here is profiles/slurm's own):
#   snakemake --profile profiles/slurm --profile profiles/slurm-test ...
# On its own it is not a SLURM profile. Only what the one-node test cluster needs differs:
slurm-init-seconds-before-status-checks: 5  # the test cluster starts a job within a second and the
                                            # smoke jobs last seconds: the real 20 s wait before each
                                            # poll would dominate the test's run time. Still far below
                                            # MinJobAge/3 (3600 s/3 on the test cluster), so the squeue status check holds
