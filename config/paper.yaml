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

grain_defaults: &grains
  n_particles: 5000
  box_width: 1.0
  mean_diameter: 0.01
  diameter_spread: 0.05
  young_modulus: 1.0e+10
  stiffness_ratio: 0.5
  density: 2600.0
  gravity: 9.81

scenes:
  case1:
    case: 1
    seeds: {first: 1, count: 1812}
    simulation:
      <<: *grains
      deposition: {friction_deg: 30.0}
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.10]}
  case2:
    case: 2
    seeds: {first: 1, count: 5324}
    runtime_minutes: 120        # one N = 5000 Case 2 packing took 27-51 min wall on the workstation (README); other seeds punch deeper
    simulation:
      <<: *grains
      deposition: {friction_deg: 0.0}
      loading: {friction_deg: 30.0, footing_width: 0.045, surface_load: 44400.0, approach: until_force, push_speed: 0.05, after_first_reach: hold}
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.35], A: [0.08, 0.35], B: [0.15, 0.35]}
      mirror: true
  packing:
    case: 1
    seeds: {first: 1, count: 1}
    runtime_minutes: 120        # one N = 50 000, L = 10 m packing took 36 min wall (1 873 CPU-s) here, 2026-12-15 (bench/RESULTS.md)
    mem_mb: 1500                # its YADE job peaked at 452 MB RSS, the extraction (50 000 Voronoi cells) at 490 MB
    simulation:
      <<: *grains
      n_particles: 50000
      box_width: 10.0
      deposition: {friction_deg: 30.0}
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.10]}
      packing_sample: {point: O, band_half_height: 0.005, wall_clearance: 0.5}
