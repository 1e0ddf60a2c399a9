# Stability matrix: the scene at small N on the cases nobody tuned it for. Every case is a
# physically valid input and must finish and pass its physics checks (force balance, kinetic energy
# at rest, overlap below the guard, dt following the stiffness), except the cases built to fail,
# which say so with `expect:` (guard, not converged) and must stop with that specific cause,
# recorded as a failed run. The table's `expected` and `as_expected` columns compare (a guard on a
# valid input, such as equal disks, is a defect, not a verdict). Run it with
#     .venv/bin/snakemake --cores 1 --configfile config/stability.yaml stability
# → results/stability/tables/stability.csv (report: Numerics). `studies: {stability: true}` also
# adds that table to rule all. Same keys as config/smoke.yaml; values from the smoke scenes except the one each case
# varies (the scene name says which). YAML 1.1: write floats as 1.0e+11, not 1.0e11.

study: stability          # everything this config makes goes under results/stability/

studies:
  stability: true        # every scene below is a cell of the matrix

yade:
  executable: yade
  isolate_network: true
  retries: 1
  progress_interval_s: 5.0

grain_defaults: &grains
  n_particles: 300
  box_width: 0.15
  mean_diameter: 0.01
  diameter_spread: 0.05
  young_modulus: 1.0e+10
  stiffness_ratio: 0.5
  density: 2600.0
  gravity: 9.81

band_defaults: &bands
  bin_height: 0.01
  wall_clearance: 0.02
  floor_clearance: 0.02
  surface_clearance: 0.03

measurement_defaults: &measure
  control_volume: 2.5e-5
  points: {O: [0.0, 0.06]}
  profile: *bands

# Case 2 as smoke's case2 (300 disks, 20 D wide, φ₀ = 0 then φ₁ = 30°, 2a = 4.5 D); p = 5 kPa is the
# study's 44.4 kPa scaled to a packing ~14 grains deep. 2× and 5× p go towards bearing failure.
footing_defaults: &footing
  <<: *grains
  box_width: 0.2
  deposition: {friction_deg: 0.0}

footing_measure_defaults: &footing_measure
  control_volume: 2.5e-5
  points: {O: [0.0, 0.06], A: [0.04, 0.06]}
  mirror: true
  profile: *bands

analysis:
  application: {scene: baseline}

scenes:
  baseline:
    case: 1
    seeds: {first: 1, count: 2}
    simulation:
      <<: *grains
      deposition: {friction_deg: 30.0}
    measurement: *measure
  stiff_1e11:
    case: 1
    seeds: {first: 1, count: 1}
    simulation:
      <<: *grains
      young_modulus: 1.0e+11
      deposition: {friction_deg: 30.0}
    measurement: *measure
  stiff_1e12:
    case: 1
    seeds: {first: 1, count: 1}
    simulation:
      <<: *grains
      young_modulus: 1.0e+12
      deposition: {friction_deg: 30.0}
    measurement: *measure
  soft_1e8:
    case: 1
    seeds: {first: 1, count: 1}
    simulation:
      <<: *grains
      young_modulus: 1.0e+8
      deposition: {friction_deg: 30.0}
    measurement: *measure
  frictionless:
    case: 1
    seeds: {first: 1, count: 1}
    simulation:
      <<: *grains
      deposition: {friction_deg: 0.0}
    measurement: *measure
  friction_45:
    case: 1
    seeds: {first: 1, count: 1}
    simulation:
      <<: *grains
      deposition: {friction_deg: 45.0}
    measurement: *measure
  monodisperse:
    case: 1
    seeds: {first: 1, count: 1}
    simulation:
      <<: *grains
      diameter_spread: 0.0
      deposition: {friction_deg: 30.0}
    measurement: *measure
  wide_spread:
    case: 1
    seeds: {first: 1, count: 1}
    simulation:
      <<: *grains
      diameter_spread: 0.3
      deposition: {friction_deg: 30.0}
    measurement: *measure
  footing_1p:
    case: 2
    seeds: {first: 1, count: 1}
    simulation:
      <<: *footing
      loading: {friction_deg: 30.0, footing_width: 0.045, surface_load: 5000.0, approach: push}
    measurement: *footing_measure
  footing_2p:
    case: 2
    seeds: {first: 1, count: 1}
    simulation:
      <<: *footing
      loading: {friction_deg: 30.0, footing_width: 0.045, surface_load: 10000.0, approach: push}
    measurement: *footing_measure
  footing_5p:
    case: 2
    seeds: {first: 1, count: 1}
    simulation:
      <<: *footing
      loading: {friction_deg: 30.0, footing_width: 0.045, surface_load: 25000.0, approach: push}
    measurement: *footing_measure
  # 30 disks in a 6-D-wide box: about 6 layers; the point and bands scaled to that height
  tiny_n30:
    case: 1
    seeds: {first: 1, count: 1}
    simulation:
      <<: *grains
      n_particles: 30
      box_width: 0.06
      deposition: {friction_deg: 30.0}
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.02]}
      profile: {bin_height: 0.005, wall_clearance: 0.01, floor_clearance: 0.005, surface_clearance: 0.01}
  # 3000 disks, 10× wider box, same depth as the baseline (the settle time in steps stays alike)
  large_n3000:
    case: 1
    seeds: {first: 1, count: 1}
    simulation:
      <<: *grains
      n_particles: 3000
      box_width: 1.5
      deposition: {friction_deg: 30.0}
    measurement: *measure
  # must stop clearly: a time step 50× the stable one trips a guard (exit 3)
  unstable_dt:
    case: 1
    expect: guard
    seeds: {first: 1, count: 1}
    simulation:
      <<: *grains
      deposition: {friction_deg: 30.0}
      testing: {dt_factor: 50.0}
    measurement: *measure
  # must stop clearly: a simulated-time cap far below the settle time (exit 4, not converged)
  capped:
    case: 1
    expect: not converged
    seeds: {first: 1, count: 1}
    simulation:
      <<: *grains
      deposition: {friction_deg: 30.0, max_time: 0.07}   # ≈ 2000 steps
    measurement: *measure
