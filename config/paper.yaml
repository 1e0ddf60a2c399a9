# The study's full ensembles, for a cluster: Case 1 (M = 1812), Case 2 (M = 5324) at N = 5000, L = 1 m,
# and the Case 1 packing sample (one L = 10 m, N = 50 000 packing).
#   .venv/bin/snakemake --profile profiles/slurm --configfile config/paper.yaml

study: paper              # everything this config makes goes under results/paper/

yade:
  executable: yade
  isolate_network: true
  retries: 2
  runtime_minutes: 60
  mem_mb: 2000
  progress_interval_s: 30.0
  keep_deposits: false      # 5324 deposited packings would keep ~13 GB; one Case 2 scene shares none

# The scenes are the study's (config/shared/study_scenes.yaml); here only their seeds, limits and the
# packing sample's size.
scenes:
  case1:
    from: case1
    seeds: {first: 1, count: 1812}
  case2:
    from: case2                 # the study's protocol, as the default config runs it
    seeds: {first: 1, count: 5324}
    runtime_minutes: 120        # one N = 5000 Case 2 packing took 27-51 min wall on the workstation (docs/measurements/); other seeds punch deeper
  packing:
    from: case1
    seeds: {first: 1, count: 1}
    runtime_minutes: 120        # one N = 50 000, L = 10 m packing took 36 min wall (1 873 CPU-s) here, 2026-12-15 (bench/RESULTS.md)
    mem_mb: 1500                # its YADE job peaked at 452 MB RSS, the extraction (50 000 Voronoi cells) at 490 MB
    simulation:
      n_particles: 50000
      box_width: 10.0
    measurement:
      packing_sample: {point: O, band_half_height: 0.005, wall_clearance: 0.5}
