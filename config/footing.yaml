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
    case: 2
    seeds: {first: 1, count: 16}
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
      loading:
        friction_deg: 30.0        # φ₁ = π/6
        footing_width: 0.045      # 2a [m]
        surface_load: 44400.0     # p [Pa]
        approach: until_force     # the study's: pushed at push_speed (the schema's 5 cm/s), stopped at the first reach of 2a·p
    measurement:
      control_volume: 2.5e-5
      points: {O: [0.0, 0.35], A: [0.08, 0.35], B: [0.15, 0.35]}
      mirror: true

analysis:
  application: {scene: case2}     # the buried frame from the only scene (point O, Σ_zz)
