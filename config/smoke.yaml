# Tiny scenes for the tests: every path of the pipeline (Case 1, Case 2 with footing, packing
# sample, mirrors) in seconds. The scenes start from the small scenes (config/shared/small_scenes.yaml:
# the study's physics, docs/science.md, with N, L, the footing load and the bands scaled to a packing
# ~15 grains deep) and say only what they change.

study: smoke              # everything this config makes goes under results/smoke/

yade:
  executable: yade
  isolate_network: true
  retries: 1
  progress_interval_s: 2.0

# the response to the footing (and Case 1's slab forces), scaled to a packing ~0.13 m deep (the
# defaults are the study's heights, above it)
response_defaults: &response
  slab_heights: [0.04, 0.08]
  band_heights: [0.035, 0.085]
  region_half_width: 0.06
  region_min_h: 0.04

scenes:
  case1:
    from: small_case1
    seeds: {first: 1, count: 3}
    simulation: {n_particles: 200, box_width: 0.12}
    measurement: {response: *response}
  case2:
    from: small_case2       # as it is: 300 disks, the footing pushed to 2a·p = 0.045 m × 5 kPa and held
    seeds: {first: 1, count: 2}
    measurement: {response: *response}
  packing:
    from: small_case1
    seeds: {first: 1, count: 1}
    simulation: {n_particles: 400, box_width: 0.3}
    measurement:
      points: {O: [0.0, 0.05]}
      response: *response
      packing_sample: {point: O, band_half_height: 0.005, wall_clearance: 0.03}
