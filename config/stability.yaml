# Stability matrix: the scene at small N on the cases nobody tuned it for. Every case is a
# physically valid input and must finish and pass its physics checks (force balance, kinetic energy
# at rest, overlap below the guard, dt following the stiffness), except the cases built to fail,
# which say so with `expect:` (guard, not converged) and must stop with that specific cause,
# recorded as a failed run. The table's `expected` and `as_expected` columns compare (a guard on a
# valid input, such as equal disks, is a defect, not a verdict). Run it with
#     .venv/bin/snakemake --cores 1 --configfile config/stability.yaml stability
# → results/stability/tables/stability.csv (report: Numerics). `studies: {stability: true}` also
# adds that table to rule all. Every scene starts from the small scenes (config/shared/small_scenes.yaml:
# small_case1 is the baseline, 300 disks 15 D wide; small_case2 the smoke config's footing) and
# changes only what its case varies (the scene name says which). YAML 1.1: write floats as 1.0e+11,
# not 1.0e11.

study: stability          # everything this config makes goes under results/stability/

studies:
  stability: true        # every scene below is a cell of the matrix

yade:
  executable: yade
  isolate_network: true
  retries: 1
  progress_interval_s: 5.0

analysis:
  application: {scene: baseline}

scenes:
  baseline:
    from: small_case1
    seeds: {first: 1, count: 2}
  stiff_1e11:
    from: small_case1
    seeds: {first: 1, count: 1}
    simulation: {young_modulus: 1.0e+11}
  stiff_1e12:
    from: small_case1
    seeds: {first: 1, count: 1}
    simulation: {young_modulus: 1.0e+12}
  soft_1e8:
    from: small_case1
    seeds: {first: 1, count: 1}
    simulation: {young_modulus: 1.0e+8}
  frictionless:
    from: small_case1
    seeds: {first: 1, count: 1}
    simulation: {deposition: {friction_deg: 0.0}}
  friction_45:
    from: small_case1
    seeds: {first: 1, count: 1}
    simulation: {deposition: {friction_deg: 45.0}}
  monodisperse:
    from: small_case1
    seeds: {first: 1, count: 1}
    simulation: {diameter_spread: 0.0}
  wide_spread:
    from: small_case1
    seeds: {first: 1, count: 1}
    simulation: {diameter_spread: 0.3}
  # Case 2 as smoke's case2 (300 disks, 20 D wide, φ₀ = 0 then φ₁ = 30°, 2a = 4.5 D); p = 5 kPa is the
  # study's 44.4 kPa scaled to a packing ~14 grains deep. 2× and 5× p go towards bearing failure.
  footing_1p:
    from: small_case2
    seeds: {first: 1, count: 1}
  footing_2p:
    from: small_case2
    seeds: {first: 1, count: 1}
    simulation: {loading: {surface_load: 10000.0}}
  footing_5p:
    from: small_case2
    seeds: {first: 1, count: 1}
    simulation: {loading: {surface_load: 25000.0}}
  # 30 disks in a 6-D-wide box: about 6 layers; the point and bands scaled to that height
  tiny_n30:
    from: small_case1
    seeds: {first: 1, count: 1}
    simulation: {n_particles: 30, box_width: 0.06}
    measurement:
      points: {O: [0.0, 0.02]}
      profile: {bin_height: 0.005, wall_clearance: 0.01, floor_clearance: 0.005, surface_clearance: 0.01}
  # 3000 disks, 10× wider box, same depth as the baseline (the settle time in steps stays alike)
  large_n3000:
    from: small_case1
    seeds: {first: 1, count: 1}
    simulation: {n_particles: 3000, box_width: 1.5}
  # must stop clearly: a time step 50× the stable one trips a guard (exit 3)
  unstable_dt:
    from: small_case1
    expect: guard
    seeds: {first: 1, count: 1}
    simulation: {testing: {dt_factor: 50.0}}
  # must stop clearly: a simulated-time cap far below the settle time (exit 4, not converged)
  capped:
    from: small_case1
    expect: not converged
    seeds: {first: 1, count: 1}
    simulation: {deposition: {max_time: 0.07}}   # ≈ 2000 steps
