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
    from: case2             # the study's scene (config/shared/study_scenes.yaml) at the reference's N and L, with the levers
    seeds: {first: 1, count: 12}
    runtime_minutes: 60
    simulation: &fast
      n_particles: 2250
      box_width: 0.45
      deposition:
        stiffness_factor: 0.03
      loading:
        approach: load
        ramp_time: 0.25
        switch_ke_ratio: 0.0001
        push_speed: null      # the stopped footing's keys do not apply to a load ramp
        after_first_reach: null
  fast_ramp05:
    from: case2
    seeds: {first: 1, count: 12}
    runtime_minutes: 60
    simulation:
      <<: *fast
      loading:
        approach: load
        ramp_time: 0.5
        switch_ke_ratio: 0.0001
        push_speed: null
        after_first_reach: null
analysis:
  application:
    scene: fast
