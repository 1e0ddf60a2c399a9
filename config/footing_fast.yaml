# Case 2 alone at the study's geometry and N, 16 packings, with the two Case 2 speed levers that
# the footing-protocol study found faithful within about 1 SE at N = 900
# (docs/measurements/footing-settlement.md): a load-controlled footing and the early friction switch.
# config/footing.yaml is the same ensemble with the default protocol. Run 2026-12-15 (16 of 16 ok,
# 98 000 steps and ~490 CPU-s per packing on a loaded machine): docs/measurements/footing-fast.md.
# At this size the load ramp is not quasi-static: 0.25 s settled 21 ± 10 mm less than 0.5 s on the same
# packings (paired, 5 seeds; docs/measurements/speed-levers.md).
#   ./run.sh --configfile config/footing_fast.yaml     → results/footing_fast/report.html

study: footing_fast       # everything this config makes goes under results/footing_fast/

yade:
  executable: yade
  isolate_network: true

scenes:
  case2:
    from: case2                   # the study's scene (config/shared/study_scenes.yaml), with the speed levers below
    seeds: {first: 1, count: 16}
    runtime_minutes: 120          # its time limit on SLURM (one packing took up to 51 min here)
    simulation:
      loading:
        approach: load            # free footing under a force ramped to 2a·p in ramp_time (speed lever)
        ramp_time: 0.5
        switch_ke_ratio: 1.0e-4   # early friction switch once the column has landed (speed lever)
        push_speed: null          # the stopped footing's keys (study_scenes.yaml) do not apply to a load ramp
        after_first_reach: null

analysis:
  application: {scene: case2}     # the buried frame from the only scene (point O, Σ_zz)
