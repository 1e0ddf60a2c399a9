# Case 2 alone at the study's geometry and N: an ensemble of 16 footing packings, beside
# the default config (which can afford only one). Same scene as config/config.yaml's case2.
#   ./run.sh --configfile config/footing.yaml     → results/footing/report.html
# Cost here: ~9-27 min of one core per packing (docs/measurements/), so ~1.5-3.5 h on 2 cores.

study: footing            # everything this config makes goes under results/footing/

yade:
  executable: yade
  isolate_network: true

scenes:
  case2:
    from: case2                   # the study's scene (config/shared/study_scenes.yaml)
    seeds: {first: 1, count: 16}
    runtime_minutes: 120
    simulation:
      loading:
        after_first_reach: stop   # stopped at the first reach, not held

analysis:
  application: {scene: case2}     # the buried frame from the only scene (point O, Σ_zz)
