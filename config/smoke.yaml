# Tiny scenes for the tests: every path of the pipeline (Case 1, Case 2 with footing, packing
# sample, mirrors) in seconds. Same keys as config/config.yaml; physics values from the study (docs/science.md) except
# N, L, the footing load and the bands, which are scaled to a packing ~15 grains deep.

study: smoke              # everything this config makes goes under results/smoke/

yade:
  executable: yade
  isolate_network: true
  retries: 1
  progress_interval_s: 2.0

grain_defaults: &grains
  n_particles: 200
  box_width: 0.12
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

# the response to the footing (and Case 1's slab forces), scaled to a packing ~0.13 m deep (the
# defaults are the study's heights, above it)
response_defaults: &response
  slab_heights: [0.04, 0.08]
  band_heights: [0.035, 0.085]
  region_half_width: 0.06
  region_min_h: 0.04

scenes:
  case1:
    case: 1
    seeds: {first: 1, count: 3}
    simulation:
      <<: *grains
      deposition: {friction_deg: 30.0}
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.06]}
      profile: *bands
      response: *response
  case2:
    case: 2
    seeds: {first: 1, count: 2}
    simulation:
      <<: *grains
      n_particles: 300
      box_width: 0.2
      deposition: {friction_deg: 0.0}
      loading: {friction_deg: 30.0, footing_width: 0.045, surface_load: 5000.0, approach: push}
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.06], A: [0.04, 0.06]}
      mirror: true
      profile: *bands
      response: *response
  packing:
    case: 1
    seeds: {first: 1, count: 1}
    simulation:
      <<: *grains
      n_particles: 400
      box_width: 0.3
      deposition: {friction_deg: 30.0}
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.05]}
      profile: *bands
      response: *response
      packing_sample: {point: O, band_half_height: 0.005, wall_clearance: 0.03}
