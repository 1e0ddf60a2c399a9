# Case 2 speed levers: bench/case2_soft5000.yaml with the load ramped in 0.25 s instead of 0.5 s, same seeds: the same
# pre-load packings (the deposition is deterministic), so the two give the paired quasi-static test of the
# approach at the study's size (docs/measurements/speed-levers.md).

study: footing_soft_ramp025   # footing_soft with the load ramp twice as fast (paired quasi-static test)

yade:
  executable: yade
  isolate_network: true

scenes:
  case2:
    from: case2                   # the study's scene (config/shared/study_scenes.yaml), with the speed levers below
    seeds: {first: 1, count: 12}
    runtime_minutes: 120          # its time limit on SLURM (one packing took up to 51 min here)
    simulation:
      deposition:
        stiffness_factor: 0.03    # deposition at E/33, stiffened back to E before the friction switch (speed lever)
      loading:
        approach: load            # free footing under a force ramped to 2a·p in ramp_time (speed lever)
        ramp_time: 0.25
        switch_ke_ratio: 1.0e-4   # early friction switch once the column has landed (speed lever)
        push_speed: null          # the stopped footing's keys (study_scenes.yaml) do not apply to a load ramp
        after_first_reach: null

analysis:
  application: {scene: case2}     # the buried frame from the only scene (point O, Σ_zz)
