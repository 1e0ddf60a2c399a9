# The small scenes: the study's (study_scenes.yaml) at a size that runs in seconds, for the configs
# that check the pipeline rather than measure the study (smoke, adaptive, stability, knobs) and for
# the tests. Each starts `from:` the study's scene, so the grain constants, the friction angles and
# the footing's width are the study's, written once there; here only what a packing ~14 grains deep
# changes: N = 300 disks, the box, the control points, the bands and, in Case 2, the load.
# A config's scene says `from: small_case1` or `from: small_case2` and only what it changes
# (src/granular/config_files.py; tests/test_small_configs.py lists each config's changes).

band_defaults: &bands       # the bands of the stress profile, scaled to a packing ~0.13 m deep
  bin_height: 0.01
  wall_clearance: 0.02
  floor_clearance: 0.02
  surface_clearance: 0.03

scenes:
  small_case1:              # Case 1: 300 disks in a box 15 D wide (the stability matrix's baseline)
    from: case1
    simulation:
      n_particles: 300
      box_width: 0.15
    measurement:
      points: {O: [0.0, 0.06]}
      profile: *bands
  small_case2:              # Case 2: 300 disks, 20 D wide, the study's footing 2a = 4.5 D
    from: case2
    simulation:
      n_particles: 300
      box_width: 0.2
      loading:
        surface_load: 5000.0  # p: the study's 44.4 kPa scaled to a packing ~14 grains deep
        approach: push        # pushed, then held at 2a·p until the packing is at rest
        push_speed: null      # the stopped footing's keys (study_scenes.yaml) do not apply to a push
        after_first_reach: null
    measurement:
      points: {O: [0.0, 0.06], A: [0.04, 0.06], B: null}
      profile: *bands
