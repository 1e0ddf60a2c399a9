# Adaptive ensembles: each scene grows in batches until the relative standard error of
# its ensemble means is at the target, or until max_count packings (docs/running.md, "Adaptive ensembles").
# Small scenes, so that the whole study runs on a workstation in a few minutes: a Case 1 packing of
# 600 grains (a few CPU-s each) and the small Case 2 footing of config/shared/small_scenes.yaml, as
# the smoke config runs it (with mirrors, pooled per packing). The batch decisions are
# results/adaptive/<scene>/target/batch_<k>.json; the trail is in summary.json ("targets") and the
# report (category "Ensemble size"), beside the planning table of the packings and core-hours a
# relative SE of 10 %, 5 %, 2 %, 1 % needs (tables/planning.csv).
#     ./run.sh --configfile config/adaptive.yaml        # → results/adaptive/report.html

study: adaptive           # everything this config makes goes under results/adaptive/

yade:
  executable: yade
  isolate_network: true
  retries: 1
  progress_interval_s: 5.0

scenes:
  case1:
    from: small_case1
    seeds: {first: 1, count: 8}   # the first batch
    # SE/|mean| of Σ_zz and Σ_xx at O at most 15 %: at their CV of 0.8–0.9 (measured), 30–40
    # packings; here met after the 4th batch (M = 32), ~4 CPU-s each
    target: {points: [O], components: [zz, xx], relative_se: 0.15, batch: 8, max_count: 96}
    simulation: {n_particles: 600, box_width: 0.2}
    measurement:
      points: {O: [0.0, 0.10]}
  case2:
    from: small_case2
    seeds: {first: 1, count: 6}
    # O, and A pooled with its mirror A_m (the two cells averaged per packing): at most 15 %. O's
    # CV is about 1 (A's pooled 0.5–0.6): 15 % needs ~45 packings, so this one stops at max_count
    target: {points: [O, A], components: [zz, xx], relative_se: 0.15, batch: 6, max_count: 24}
