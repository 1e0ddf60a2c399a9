# Default workstation ensemble: both cases of docs/science.md at the study's geometry and N, and a
# Case 1 packing sample 3 m wide (the study's is 10 m: config/paper.yaml).
# Every scene has three parts:
#   seeds:       which packings to make (first, count)
#   simulation:  the physics YADE builds and runs (schema: workflow/schemas/simulation.schema.yaml);
#                it is the run's identity (scene.json, config_hash): a change reruns the scene's packings
#   measurement: what the extraction measures in each packing (control points, bands, V^c)

study: default            # everything this config makes goes under results/default/

yade:
  executable: yade          # Debian's yade (2023.02a); runs under /usr/bin/python3
  isolate_network: true     # run YADE in its own network namespace: YADE always opens an XMLRPC
                            # and a telnet port; there they are unreachable from the host
  progress_interval_s: 10.0 # seconds between YADE's progress lines (a print setting: changing it reruns nothing)

grain_defaults: &grains
  n_particles: 5000         # N
  box_width: 1.0            # L [m]
  mean_diameter: 0.01       # D [m]
  diameter_spread: 0.05     # ΔD/D (uniform in D ± ΔD)
  young_modulus: 1.0e+10     # E [Pa]
  stiffness_ratio: 0.5      # k_s/k_n (not fixed by the study; YADE FrictMat.poisson)
  density: 2600.0           # ρ_s [kg/m³]
  gravity: 9.81             # g [m/s²]

scenes:
  case1:
    case: 1
    seeds: {first: 1, count: 16}  # ~1-2.5 min each here, on the core Case 2 leaves (README)
    simulation:
      <<: *grains
      deposition:
        friction_deg: 30.0    # φ₀ = π/6
    measurement:
      control_volume: 2.5e-5  # V^c [m²]
      points: {O: [0.0, 0.10]}
      mirror: false
  case2:
    case: 2
    seeds: {first: 1, count: 8}   # N = 5000 Case 2 packings: 111 000-269 000 steps of deposition to rest each (12 seeds), 5-70 CPU-min here with the host's load (README)
    runtime_minutes: 90           # its time limit (the longest of 12 depositions, 268 600 steps, took 29 min here), and its priority: the long depositions start first
    simulation:
      <<: *grains
      deposition:
        friction_deg: 0.0     # φ₀ = 0, to rest (the study's)
      loading:
        friction_deg: 30.0    # φ₁ = π/6
        footing_width: 0.045  # 2a [m]
        surface_load: 44400.0 # p [Pa]
        approach: until_force # the study's: pushed at a set speed, stopped at the first reach of 2a·p
        push_speed: 0.05      # m/s: 5 and 10 cm/s measure the same state (a plateau, M = 12 paired packings); the gentler, median settlement at the stop 0.16 D (docs/measurements/push-speed.md)
        after_first_reach: hold  # then freed under 2a·p for 4 round trips of the load's wave (~29 ms): the full load reaches h_O and below, at 0.8 mm more settlement and less kinetic energy (docs/measurements/case2-protocol-study.md)
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.35], A: [0.08, 0.35], B: [0.15, 0.35]}
      mirror: true
  packing:
    case: 1
    seeds: {first: 1, count: 1}   # one packing: L = 3 m, N = 15 000 took 350 CPU-s here (README)
    runtime_minutes: 40           # its time limit and priority: it starts before the short case1 packings
    simulation:
      <<: *grains
      n_particles: 15000      # 3 x the N of case1 in a 3 x wider box: the same depth (H = 0.485 m measured)
      box_width: 3.0          # L [m]: a band of ~280 grains at h_O (the study's packing sample is 10 m)
      deposition:
        friction_deg: 30.0
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.10]}
      packing_sample: {point: O, band_half_height: 0.005, wall_clearance: 0.2}
