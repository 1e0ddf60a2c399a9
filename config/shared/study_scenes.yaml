# The study's scenes at its size (I. G. Tejada, "Boussinesq-like problems in discrete media",
# docs/science.md): N = 5000 disks of D = 1 cm in a box
# L = 1 m wide, the grain constants, Case 2's footing (2a = 4.5 cm, p = 44.4 kPa) and the control
# points. Written here once: a config's scene says `from: <name>` and only what it changes
# (src/granular/config_files.py: mappings merge key by key, other values replace, null removes a key).
# Scene blocks only; the seeds, time limits and everything else are the config's own.

grains: &grains
  n_particles: 5000         # N
  box_width: 1.0            # L [m]
  mean_diameter: 0.01       # D [m]
  diameter_spread: 0.05     # ΔD/D (uniform in D ± ΔD)
  young_modulus: 1.0e+10    # E [Pa]
  stiffness_ratio: 0.5      # k_s/k_n (not fixed by the study; YADE FrictMat.poisson)
  density: 2600.0           # ρ_s [kg/m³]
  gravity: 9.81             # g [m/s²]

scenes:
  case1:                    # Case 1: the half-space under its own weight, φ₀ = π/6
    case: 1
    simulation:
      <<: *grains
      deposition:
        friction_deg: 30.0  # φ₀ = π/6
    measurement:
      control_volume: 2.5e-5  # V^c [m²]
      points: {O: [0.0, 0.10]}
  case2:                    # Case 2: under a rigid strip footing, the study's protocol
    case: 2
    simulation:
      <<: *grains
      deposition:
        friction_deg: 0.0   # φ₀ = 0, to rest (the study's)
      loading:
        friction_deg: 30.0    # φ₁ = π/6
        footing_width: 0.045  # 2a [m]
        surface_load: 44400.0 # p [Pa]
        approach: until_force # pushed at a set speed, stopped at the first reach of 2a·p
        push_speed: 0.05      # m/s: 5 and 10 cm/s measure the same state (M = 12 paired packings; docs/measurements/push-speed.md)
        after_first_reach: hold  # then freed under 2a·p for 4 round trips of the load's wave: the full load reaches h_O (docs/measurements/case2-protocol-study.md)
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.35], A: [0.08, 0.35], B: [0.15, 0.35]}
      mirror: true
