# The Case 2 speed levers at the reference ensemble's geometry (bench/case2_reference.yaml:
# the study's column height, N = 2250 in a box of 10 footing widths, L = 0.45 m), same seeds.
#   fast:        deposition at E/33 (stiffness_factor 0.03), early friction switch, free footing under a
#                load ramped to 2a·p in 0.25 s (bench/run_bench.py FAST)
#   fast_ramp05: the same with the ramp twice as slow (0.5 s): the quasi-static test of the approach
# Compared with bench/case2_faithfulness.py (docs/measurements/soft-deposition.md).
study: case2_levers
yade:
  executable: yade
  isolate_network: true
scenes:
  fast:
    case: 2
    seeds:
      first: 1
      count: 12
    runtime_minutes: 60
    simulation:
      n_particles: 2250
      box_width: 0.45
      mean_diameter: 0.01
      diameter_spread: 0.05
      young_modulus: 10000000000.0
      stiffness_ratio: 0.5
      density: 2600.0
      gravity: 9.81
      deposition:
        friction_deg: 0.0
        stiffness_factor: 0.03
      loading:
        friction_deg: 30.0
        footing_width: 0.045
        surface_load: 44400.0
        approach: load
        ramp_time: 0.25
        switch_ke_ratio: 0.0001
    measurement:
      control_volume: 2.5e-05
      points:
        O:
        - 0.0
        - 0.35
        A:
        - 0.08
        - 0.35
        B:
        - 0.15
        - 0.35
      mirror: true
  fast_ramp05:
    case: 2
    seeds:
      first: 1
      count: 12
    runtime_minutes: 60
    simulation:
      n_particles: 2250
      box_width: 0.45
      mean_diameter: 0.01
      diameter_spread: 0.05
      young_modulus: 10000000000.0
      stiffness_ratio: 0.5
      density: 2600.0
      gravity: 9.81
      deposition:
        friction_deg: 0.0
        stiffness_factor: 0.03
      loading:
        friction_deg: 30.0
        footing_width: 0.045
        surface_load: 44400.0
        approach: load
        ramp_time: 0.5
        switch_ke_ratio: 0.0001
    measurement:
      control_volume: 2.5e-05
      points:
        O:
        - 0.0
        - 0.35
        A:
        - 0.08
        - 0.35
        B:
        - 0.15
        - 0.35
      mirror: true
analysis:
  application:
    scene: fast
