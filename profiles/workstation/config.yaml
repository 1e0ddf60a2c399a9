# Workstation profile (./run.sh uses it; named so that Snakemake does not load it on its own): every core, one single-threaded YADE per core.
cores: all                  # YADE runs with -j1 (bit-reproducible; -j2 was ~12x slower here), so
                            # parallelism comes from running one seed per core
rerun-incomplete: true      # a killed run leaves incomplete outputs: redo exactly those on restart
keep-going: true            # one failing job does not stop the independent seeds
show-failed-logs: true      # print the log of a failed job (the scene's message names the cause)
printshellcmds: true        # say what runs
latency-wait: 5             # shared file systems may show outputs late
rerun-triggers: [mtime, params, input, code]  # a changed scene config or script reruns what it feeds
