# Reference ensemble of the Case 2 speed levers: the plain pour (makeCloud at 2x the settled height, 0.5*PWaveTimeStep,
# check every 1000 steps) followed by the default quasi-static push (5 cm/s; halving it moved the
# mean settlement +0.2 SE, docs/measurements/footing-settlement.md). The study's column height (N/L = 5000 per m) in a box
# of 10 footing widths: N = 2250, L = 0.45 m. Reused by every faithfulness comparison of those levers.
study: case2_reference

yade:
  executable: yade
  isolate_network: true

scenes:
  case2:
    from: case2                   # the study's scene (config/shared/study_scenes.yaml) at N = 2250, L = 0.45 m
    seeds: {first: 1, count: 12}
    runtime_minutes: 240
    simulation:
      n_particles: 2250
      box_width: 0.45
      deposition:
        start: makecloud
        cloud_height_factor: 2.0
        damping: 0.2
        damp_gravity: true
      time_step: {mode: pwave, pwave_factor: 0.5}
      equilibrium: {check_interval: 1000}
      loading:
        approach: push            # the held footing these measurements were made with (the default before 0.12)
        push_speed: null          # the stopped footing's keys do not apply to the held footing
        after_first_reach: null

analysis:
  application: {scene: case2}
