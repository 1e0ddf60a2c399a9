# Case 2 speed levers: bench/case2_soft5000.yaml with the load ramped in 0.25 s instead of 0.5 s, same seeds: the same
# pre-load packings (the deposition is deterministic), so the two give the paired quasi-static test of the
# approach at the study's size (docs/measurements/speed-levers.md).

study: footing_soft_ramp025   # footing_soft with the load ramp twice as fast (paired quasi-static test)

yade:
  executable: yade
  isolate_network: true

scenes:
  case2:
    case: 2
    seeds: {first: 1, count: 12}
    runtime_minutes: 120          # its time limit on SLURM (one packing took up to 51 min here)
    simulation:
      n_particles: 5000           # N
      box_width: 1.0              # L [m]
      mean_diameter: 0.01         # D [m]
      diameter_spread: 0.05       # ΔD/D
      young_modulus: 1.0e+10      # E [Pa]
      stiffness_ratio: 0.5        # k_s/k_n
      density: 2600.0             # ρ_s [kg/m³]
      gravity: 9.81               # g [m/s²]
      deposition:
        friction_deg: 0.0         # φ₀ = 0
        stiffness_factor: 0.03    # deposition at E/33, stiffened back to E before the friction switch (speed lever)
      loading:
        friction_deg: 30.0        # φ₁ = π/6
        footing_width: 0.045      # 2a [m]
        surface_load: 44400.0     # p [Pa]
        approach: load            # free footing under a force ramped to 2a·p in ramp_time (speed lever)
        ramp_time: 0.25
        switch_ke_ratio: 1.0e-4   # early friction switch once the column has landed (speed lever)
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.35], A: [0.08, 0.35], B: [0.15, 0.35]}
      mirror: true

analysis:
  application: {scene: case2}     # the buried frame from the only scene (point O, Σ_zz)
