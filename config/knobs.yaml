# Error against cost of the numerical knobs: Case 1, N = 500 disks in a 20-D-wide box,
# the same seeds for every setting; one knob at a time is moved away from the defaults
# (scene knob_default). The scenes of studies.knobs feed rule knob_study → results/knobs/tables/knobs.csv and
# results/knobs/figures/knobs.png (report: Numerics): the change of porosity, K0 and mean Σ_zz at O against
# each knob's tightest setting, in ensemble standard errors, against the mean CPU time per run.
#     .venv/bin/snakemake --cores 1 --configfile config/knobs.yaml knobs
# YAML 1.1: write floats as 1.0e-7, not 1e-7.

study: knobs              # everything this config makes goes under results/knobs/

yade:
  executable: yade
  isolate_network: true
  retries: 1
  progress_interval_s: 10.0

grain_defaults: &grains
  n_particles: 500
  box_width: 0.2
  mean_diameter: 0.01
  diameter_spread: 0.05
  young_modulus: 1.0e+10
  stiffness_ratio: 0.5
  density: 2600.0
  gravity: 9.81
  # the defaults of the study, pinned (the schema defaults may move); each knob scene overrides one block
  time_step: {safety_factor: 0.5}
  equilibrium: {unbalanced_force: 0.01, kinetic_energy: 1.0e-6}
  deposition: {damping: 0.2}

seed_defaults: &seeds {first: 1, count: 4}

measurement_defaults: &measure
  control_volume: 2.5e-5
  points: {O: [0.0, 0.08]}
  profile: {bin_height: 0.01, wall_clearance: 0.02, floor_clearance: 0.02, surface_clearance: 0.03}

analysis:
  application: {scene: knob_default}

studies:
  knobs:                   # each scene moves one knob away from the default
    default: knob_default
    scenes: [knob_default, knob_safety_0p3, knob_safety_0p7, knob_safety_0p9, knob_unbalanced_0p001,
             knob_unbalanced_0p05, knob_kinetic_1em7, knob_kinetic_1em5, knob_damping_0p1, knob_damping_0p4]

scenes:
  knob_default:            # safety 0.5, unbalanced 0.01, KE/(W·D) 1e-6, damping 0.2
    case: 1
    seeds: *seeds
    simulation: *grains
    measurement: *measure
  knob_safety_0p3:
    case: 1
    seeds: *seeds
    simulation: {<<: *grains, time_step: {safety_factor: 0.3}}
    measurement: *measure
  knob_safety_0p7:
    case: 1
    seeds: *seeds
    simulation: {<<: *grains, time_step: {safety_factor: 0.7}}
    measurement: *measure
  knob_safety_0p9:
    case: 1
    seeds: *seeds
    simulation: {<<: *grains, time_step: {safety_factor: 0.9}}
    measurement: *measure
  knob_unbalanced_0p001:
    case: 1
    seeds: *seeds
    simulation: {<<: *grains, equilibrium: {unbalanced_force: 0.001}}
    measurement: *measure
  knob_unbalanced_0p05:
    case: 1
    seeds: *seeds
    simulation: {<<: *grains, equilibrium: {unbalanced_force: 0.05}}
    measurement: *measure
  knob_kinetic_1em7:
    case: 1
    seeds: *seeds
    simulation: {<<: *grains, equilibrium: {kinetic_energy: 1.0e-7}}
    measurement: *measure
  knob_kinetic_1em5:
    case: 1
    seeds: *seeds
    simulation: {<<: *grains, equilibrium: {kinetic_energy: 1.0e-5}}
    measurement: *measure
  knob_damping_0p1:
    case: 1
    seeds: *seeds
    simulation: {<<: *grains, deposition: {damping: 0.1}}
    measurement: *measure
  knob_damping_0p4:
    case: 1
    seeds: *seeds
    simulation: {<<: *grains, deposition: {damping: 0.4}}
    measurement: *measure
