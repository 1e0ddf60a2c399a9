# Adaptive ensembles: each scene grows in batches until the relative standard error of
# its ensemble means is at the target, or until max_count packings (docs/running.md, "Adaptive ensembles").
# Small scenes, so that the whole study runs on a workstation in a few minutes: a Case 1 packing of
# 600 grains (a few CPU-s each) and the smoke config's Case 2 footing (with mirrors, pooled per
# packing). The batch decisions are results/adaptive/<scene>/target/batch_<k>.json; the trail is in
# summary.json ("targets") and the report (category "Ensemble size"), beside the planning table of
# the packings and core-hours a relative SE of 10 %, 5 %, 2 %, 1 % needs (tables/planning.csv).
#     ./run.sh --configfile config/adaptive.yaml        # → results/adaptive/report.html

study: adaptive           # everything this config makes goes under results/adaptive/

yade:
  executable: yade
  isolate_network: true
  retries: 1
  progress_interval_s: 5.0

grain_defaults: &grains
  n_particles: 600
  box_width: 0.2
  mean_diameter: 0.01
  diameter_spread: 0.05
  young_modulus: 1.0e+10
  stiffness_ratio: 0.5
  density: 2600.0
  gravity: 9.81

band_defaults: &bands
  bin_height: 0.01
  wall_clearance: 0.02
  floor_clearance: 0.02
  surface_clearance: 0.03

scenes:
  case1:
    case: 1
    seeds: {first: 1, count: 8}   # the first batch
    # SE/|mean| of Σ_zz and Σ_xx at O at most 15 %: at their CV of 0.8–0.9 (measured), 30–40
    # packings; here met after the 4th batch (M = 32), ~4 CPU-s each
    target: {points: [O], components: [zz, xx], relative_se: 0.15, batch: 8, max_count: 96}
    simulation:
      <<: *grains
      deposition: {friction_deg: 30.0}
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.10]}
      profile: *bands
  case2:
    case: 2
    seeds: {first: 1, count: 6}
    # O, and A pooled with its mirror A_m (the two cells averaged per packing): at most 15 %. O's
    # CV is about 1 (A's pooled 0.5–0.6): 15 % needs ~45 packings, so this one stops at max_count
    target: {points: [O, A], components: [zz, xx], relative_se: 0.15, batch: 6, max_count: 24}
    simulation:
      <<: *grains
      n_particles: 300
      deposition: {friction_deg: 0.0}
      loading: {friction_deg: 30.0, footing_width: 0.045, surface_load: 5000.0, approach: push}
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.06], A: [0.04, 0.06]}
      mirror: true
      profile: *bands
