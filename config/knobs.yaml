# Error against cost of the numerical knobs: Case 1, N = 500 disks in a 20-D-wide box (the small
# Case 1 scene of config/shared/small_scenes.yaml, wider and deeper), the same seeds for every
# setting; one knob at a time is moved away from the defaults (scene knob_default). The scenes of
# studies.knobs feed rule knob_study → results/knobs/tables/knobs.csv and
# results/knobs/figures/knobs.png (report: Numerics): the change of porosity, K0 and mean Σ_zz at O
# against each knob's tightest setting, in ensemble standard errors, against the mean CPU time per run.
#     .venv/bin/snakemake --cores 1 --configfile config/knobs.yaml knobs
# YAML 1.1: write floats as 1.0e-7, not 1e-7.

study: knobs              # everything this config makes goes under results/knobs/

yade:
  executable: yade
  isolate_network: true
  retries: 1
  progress_interval_s: 10.0

# every scene starts from the small Case 1 scene, at N = 500 in a box 20 D wide, with the defaults of
# the study pinned (the schema defaults may move); each knob scene overrides one block
knob_defaults: &knob
  n_particles: 500
  box_width: 0.2
  time_step: {safety_factor: 0.5}
  equilibrium: {unbalanced_force: 0.01, kinetic_energy: 1.0e-6}
  deposition: {damping: 0.2}

seed_defaults: &seeds {first: 1, count: 4}

measurement_defaults: &measure
  points: {O: [0.0, 0.08]}

analysis:
  application: {scene: knob_default}

studies:
  knobs:                   # each scene moves one knob away from the default
    default: knob_default
    scenes: [knob_default, knob_safety_0p3, knob_safety_0p7, knob_safety_0p9, knob_unbalanced_0p001,
             knob_unbalanced_0p05, knob_kinetic_1em7, knob_kinetic_1em5, knob_damping_0p1, knob_damping_0p4]

scenes:
  knob_default:            # safety 0.5, unbalanced 0.01, KE/(W·D) 1e-6, damping 0.2
    from: small_case1
    seeds: *seeds
    simulation: *knob
    measurement: *measure
  knob_safety_0p3:
    from: small_case1
    seeds: *seeds
    simulation: {<<: *knob, time_step: {safety_factor: 0.3}}
    measurement: *measure
  knob_safety_0p7:
    from: small_case1
    seeds: *seeds
    simulation: {<<: *knob, time_step: {safety_factor: 0.7}}
    measurement: *measure
  knob_safety_0p9:
    from: small_case1
    seeds: *seeds
    simulation: {<<: *knob, time_step: {safety_factor: 0.9}}
    measurement: *measure
  knob_unbalanced_0p001:
    from: small_case1
    seeds: *seeds
    simulation: {<<: *knob, equilibrium: {unbalanced_force: 0.001}}
    measurement: *measure
  knob_unbalanced_0p05:
    from: small_case1
    seeds: *seeds
    simulation: {<<: *knob, equilibrium: {unbalanced_force: 0.05}}
    measurement: *measure
  knob_kinetic_1em7:
    from: small_case1
    seeds: *seeds
    simulation: {<<: *knob, equilibrium: {kinetic_energy: 1.0e-7}}
    measurement: *measure
  knob_kinetic_1em5:
    from: small_case1
    seeds: *seeds
    simulation: {<<: *knob, equilibrium: {kinetic_energy: 1.0e-5}}
    measurement: *measure
  knob_damping_0p1:
    from: small_case1
    seeds: *seeds
    simulation: {<<: *knob, deposition: {damping: 0.1}}
    measurement: *measure
  knob_damping_0p4:
    from: small_case1
    seeds: *seeds
    simulation: {<<: *knob, deposition: {damping: 0.4}}
    measurement: *measure
