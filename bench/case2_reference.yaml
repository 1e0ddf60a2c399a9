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
    case: 2
    seeds: {first: 1, count: 12}
    runtime_minutes: 240
    simulation:
      n_particles: 2250
      box_width: 0.45
      mean_diameter: 0.01
      diameter_spread: 0.05
      young_modulus: 1.0e+10
      stiffness_ratio: 0.5
      density: 2600.0
      gravity: 9.81
      deposition:
        friction_deg: 0.0
        start: makecloud
        cloud_height_factor: 2.0
        damping: 0.2
        damp_gravity: true
      time_step: {mode: pwave, pwave_factor: 0.5}
      equilibrium: {check_interval: 1000}
      loading:
        friction_deg: 30.0
        footing_width: 0.045
        surface_load: 44400.0
        approach: push            # the held footing these measurements were made with (the default before 0.12)
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.35], A: [0.08, 0.35], B: [0.15, 0.35]}
      mirror: true

analysis:
  application: {scene: case2}
