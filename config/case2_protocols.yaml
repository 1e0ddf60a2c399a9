# The Case 2 protocol study at the study's geometry and N: one deposition shared by every scene (so
# seed k is the same deposited packing in all of them), and the footing stopped at the first reach
# of 2a·p (approach until_force, the study's protocol) at push speeds 1 to 40 cm/s, beside the
# fix-then-rest variant and the footing held at 2a·p until rest. Rule protocol_study compares them
# against the speed → results/case2_protocols/tables/protocols.csv, protocol_steps.csv and
# figures/protocols.png (report: Case 2 protocols); docs/measurements/push-speed.md records the run.
# Cost here: 12 depositions (the frictionless deposition to rest dominates) and 8 × 12 footing
# stages (the held footing and 1 cm/s are the slow ones), hours on a workstation.
#   ./run.sh --configfile config/case2_protocols.yaml     → results/case2_protocols/report.html

study: case2_protocols    # everything this config makes goes under results/case2_protocols/

yade:
  executable: yade
  isolate_network: true

case2_defaults:
  simulation: &study_physics
    n_particles: 5000           # N
    box_width: 1.0              # L [m]
    mean_diameter: 0.01         # D [m]
    diameter_spread: 0.05       # ΔD/D
    young_modulus: 1.0e+10      # E [Pa]
    stiffness_ratio: 0.5        # k_s/k_n
    density: 2600.0             # ρ_s [kg/m³]
    gravity: 9.81               # g [m/s²]
    deposition:
      friction_deg: 0.0         # φ₀ = 0, to rest
  loading: &load
    friction_deg: 30.0          # φ₁ = π/6
    footing_width: 0.045        # 2a [m]
    surface_load: 44400.0       # p [Pa]
  measurement: &measure
    control_volume: 2.5e-5
    points: {O: [0.0, 0.35], A: [0.08, 0.35], B: [0.15, 0.35]}
    mirror: true
  seeds: &seeds {first: 1, count: 12}

scenes:
  uf1:     {case: 2, seeds: *seeds, measurement: *measure, simulation: {<<: *study_physics, loading: {<<: *load, approach: until_force, push_speed: 0.01}}, runtime_minutes: 60}
  uf2_5:   {case: 2, seeds: *seeds, measurement: *measure, simulation: {<<: *study_physics, loading: {<<: *load, approach: until_force, push_speed: 0.025}}}
  uf5:     {case: 2, seeds: *seeds, measurement: *measure, simulation: {<<: *study_physics, loading: {<<: *load, approach: until_force, push_speed: 0.05}}}
  uf10:    {case: 2, seeds: *seeds, measurement: *measure, simulation: {<<: *study_physics, loading: {<<: *load, approach: until_force, push_speed: 0.1}}}
  uf20:    {case: 2, seeds: *seeds, measurement: *measure, simulation: {<<: *study_physics, loading: {<<: *load, approach: until_force, push_speed: 0.2}}}
  uf40:    {case: 2, seeds: *seeds, measurement: *measure, simulation: {<<: *study_physics, loading: {<<: *load, approach: until_force, push_speed: 0.4}}}
  uf5_rest:  # fixed where it first reached 2a·p, then the packing relaxes to rest; records the force left
    {case: 2, seeds: *seeds, measurement: *measure, simulation: {<<: *study_physics, loading: {<<: *load, approach: until_force, push_speed: 0.05, after_first_reach: rest}}}
  push_held:  # the previous default: pushed, then held at 2a·p by the servo until rest (a bearing failure)
    {case: 2, seeds: *seeds, measurement: *measure, simulation: {<<: *study_physics, loading: {<<: *load, approach: push}}, runtime_minutes: 120}

studies:
  protocols:
    scenes: [uf1, uf2_5, uf5, uf10, uf20, uf40, uf5_rest, push_held]

analysis:
  application: {scene: uf5}
