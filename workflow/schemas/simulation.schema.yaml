$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  The `simulation:` block of one scene: the physics yade/scene.py builds and runs (see yade/FORMAT.md
  and yade/PROTOCOL.md), and so the run's identity - the workflow writes it (with the scene's name)
  to results/<study>/<scene>/scene.json, whose hash every run file records as config_hash; a change
  reruns the scene's packings. Every key has a default; a scene with a `loading` block is Case 2
  (friction switch + footing), without it Case 1 (deposition only).
type: object
additionalProperties: false
properties:
  n_particles:
    description: number of disks N
    type: integer
    minimum: 1
    default: 5000
  box_width:
    description: box width L (m); side walls at x = ±L/2, floor at h = 0
    type: number
    exclusiveMinimum: 0
    default: 1.0
  mean_diameter:
    description: mean disk diameter D (m)
    type: number
    exclusiveMinimum: 0
    default: 0.01
  diameter_spread:
    description: relative diameter spread ΔD/D (diameters uniform in D ± ΔD)
    type: number
    minimum: 0
    exclusiveMaximum: 1
    default: 0.05
  young_modulus:
    description: Young's modulus E (Pa); contact stiffness k_n = 2E R_i R_j/(R_i + R_j)
    type: number
    exclusiveMinimum: 0
    default: 1.0e+10
  stiffness_ratio:
    description: tangential/normal contact stiffness k_s/k_n (YADE FrictMat.poisson)
    type: number
    minimum: 0
    maximum: 1
    default: 0.5
  density:
    description: grain density ρ_s (kg/m³); disk mass ρ_s π r² per metre of thickness
    type: number
    exclusiveMinimum: 0
    default: 2600.0
  gravity:
    description: gravitational acceleration g (m/s²), along −h
    type: number
    exclusiveMinimum: 0
    default: 9.81
  time_step:
    description: explicit time step dt = safety_factor · sqrt(m_min / k_max) from the actual disk masses and stiffness
    type: object
    additionalProperties: false
    default: {}
    properties:
      safety_factor:
        description: fraction of sqrt(m_min/k_max); 0.7 converged, 0.8 never reached rest (unbalanced force noise ≈ 0.13), 1.0 blew up (docs/measurements/time-step.md); default 0.6
        type: number
        exclusiveMinimum: 0
        maximum: 2
        default: 0.6
      mode:
        description: '"safety" (dt from safety_factor) or "pwave" (dt = pwave_factor · YADE PWaveTimeStep() with the disk masses; the plain protocol of the benchmark, bench/run_bench.py)'
        type: string
        enum: [safety, pwave]
        default: safety
      pwave_factor:
        description: fraction of PWaveTimeStep() in mode "pwave"
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.5
  floor:
    description: >
      the box floor. Absent (the default) or kind "flat" - the plane wall at h = 0. Kind "rough" - a
      seeded row of fixed disks resting on that wall (yade/box_floor.py): from the left wall, each disk's
      diameter uniform in [min_diameter, max_diameter]·D, the gap before it uniform in [0, max_gap]·D,
      its centre lifted by a height uniform in [0, max_lift]·D above touching the wall; the row ends
      with the last disk that fits. The disks are boundary, not grains (fixed, the walls' material,
      their forces in the floor's reaction); the start packing is raised by start_lift·D to begin
      above them (start_lift ≥ max_diameter + max_lift). A flat floor templates a floor-aligned
      triangular crystal in a frictionless deposition at ΔD/D = 0.05 (docs/measurements/floor.md)
    type: object
    additionalProperties: false
    properties:
      kind:
        description: '"flat" (the plane wall) or "rough" (a row of fixed disks on it)'
        type: string
        enum: [flat, rough]
        default: flat
      min_diameter:
        description: smallest floor disk diameter, in units of D
        type: number
        exclusiveMinimum: 0
        default: 0.5
      max_diameter:
        description: largest floor disk diameter, in units of D (≥ min_diameter)
        type: number
        exclusiveMinimum: 0
        maximum: 4
        default: 1.0
      max_gap:
        description: largest gap between neighbouring floor disks, in units of D (below the smallest grain, so none falls through)
        type: number
        minimum: 0
        maximum: 0.9
        default: 0.3
      max_lift:
        description: largest lift of a floor disk's centre above touching the wall, in units of D
        type: number
        minimum: 0
        maximum: 2
        default: 0.3
      start_lift:
        description: how far the start packing is raised above the wall, in units of D (≥ max_diameter + max_lift)
        type: number
        minimum: 0
        maximum: 10
        default: 1.5
  deposition:
    description: stage 1, random cloud settling under gravity to static equilibrium
    type: object
    additionalProperties: false
    default: {}
    properties:
      friction_deg:
        description: friction angle φ₀ during deposition (degrees), grains and walls
        type: number
        minimum: 0
        maximum: 89
        default: 30.0
      cloud_solid_fraction:
        description: solid (area) fraction of the random non-overlapping start cloud; its height follows from N, D and L
        type: number
        exclusiveMinimum: 0
        maximum: 0.54
        default: 0.52
      damping:
        description: NewtonIntegrator local (non-viscous) damping during deposition
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.2
      start:
        description: '"rsa" (random sequential addition at cloud_solid_fraction) or "makecloud" (YADE SpherePack.makeCloud up to cloud_height_factor × the settled height; the plain protocol of the benchmark, bench/run_bench.py)'
        type: string
        enum: [rsa, makecloud, drop]
        default: drop
      drop_stretch:
        description: start "drop" only - the drop-and-roll packing's heights are multiplied by this factor (≥ 1), so every contact opens and the grains land in YADE
        type: number
        minimum: 1
        maximum: 2
        default: 1.25
      cloud_height_factor:
        description: start "makecloud" only - cloud height / estimated settled height
        type: number
        exclusiveMinimum: 1
        default: 2.0
      settled_solid_fraction:
        description: start "makecloud" only - solid fraction used to estimate the settled height (measured 1 − n ≈ 0.78)
        type: number
        exclusiveMinimum: 0
        maximum: 0.91
        default: 0.78
      settle_damping:
        description: local damping once the column has landed (kinetic energy below settle_ke_fraction × its peak); equal to damping = no switch (docs/measurements/deposition.md; in Case 2 0.01 packs denser and 0.05 leaves a softer surface under the footing, neither faithful, docs/measurements/fast-deposition.md)
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.2
      settle_ke_fraction:
        description: the damping switches to settle_damping when the kinetic energy at a check falls below this fraction of its running peak
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.01
      damp_gravity:
        description: whether the local damping also damps gravity (YADE dampGravity); false lets grains fall freely (about half the steps) but the unbalanced-force ratio was seen to stall at 0.014-0.024 (docs/measurements/deposition.md)
        type: boolean
        default: true
      stiffness_factor:
        description: a Case 2 speed lever - the deposition runs with Young's modulus f·E (dt larger by 1/√f), then the stage "stiffen" brings every material and contact back to E in levels of at most ×2 and to rest; 1 = off (docs/measurements/soft-deposition.md, speed-levers.md). Not faithful at the study's size - at N = 5000, L = 1 m, f = 0.03 locked horizontal stress into the packing (pre-load K0 1.06 against 0.83, +5.5 SE; porosity -3.4 SE over 12 and 16 packings), so keep it off for production runs
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 1.0
      max_time:
        description: cap on the stage's simulated time (s); reaching it without equilibrium exits 4 (not converged). A time, not a step count, so stiffer grains (dt ∝ 1/√E) get the same physical time; 10 s ≈ 280 000 steps at the study's E, about 3× the slowest deposition seen (Case 2, φ₀ = 0)
        type: number
        exclusiveMinimum: 0
        default: 10.0
  loading:
    description: Case 2 only (absent in Case 1) - friction switch to φ₁, then a rigid strip footing servo-loaded to 2a·p
    type: object
    additionalProperties: false
    properties:
      friction_deg:
        description: friction angle φ₁ set on every contact and material (walls, footing) before loading (degrees)
        type: number
        minimum: 0
        maximum: 89
        default: 30.0
      footing_width:
        description: footing width 2a (m), centred at x = 0
        type: number
        exclusiveMinimum: 0
        default: 0.045
      surface_load:
        description: target mean pressure p under the footing (Pa); target force 2a·p per metre
        type: number
        exclusiveMinimum: 0
        default: 44400.0
      footing_thickness:
        description: footing height (m) of the rigid box. It must stand above the surface after the settlement, so that no grain lands on its top (a footing loaded from above carries none); 0.01 was buried in every run at the study's load (settlement 4-8 D), and a smooth 0.01 footing never came to rest (a grain spinning freely on its top). 0.1 against 0.01 moved the settlement by -0.4 SE (docs/measurements/footing-settlement.md)
        type: number
        exclusiveMinimum: 0
        default: 0.1
      switch_ke_ratio:
        description: 'absent (default) - the frictionless deposition runs to rest, as the study does. Set - it ends as soon as the column has landed (kinetic energy below deposition.settle_ke_fraction × its peak) and KE/(W·D) is below this ratio; friction φ₁ is then switched on and a stage "settle" brings the packing to rest before the pre-load record and the footing (a speed lever, yade/PROTOCOL.md; it freezes the packing in mid-rearrangement, docs/measurements/fast-deposition.md)'
        type: number
        exclusiveMinimum: 0
      approach:
        description: '"until_force" (default) - the study''s protocol, a kinematic footing moved down at push_speed from the free surface; the footing stage ends at the first step whose vertical force on it reaches 2a·p, and what follows is after_first_reach; "push" - a kinematic footing moved at max_speed, then by the stiffness servo (servo_gain, hold_fraction) and held at 2a·p until the packing is at rest, at the study''s load a bearing failure (a different experiment: chosen by name only); "load" - a free rigid footing (vertical translation only) under a downward force ramped from 0 to 2a·p in ramp_time, then after_ramp (yade/PROTOCOL.md, "Stages")'
        type: string
        enum: [until_force, push, load]
        default: until_force
      push_speed:
        description: approach "until_force" only - the footing's constant downward speed (m/s) until its force first reaches 2a·p (docs/measurements/push-speed.md)
        type: number
        exclusiveMinimum: 0
        default: 0.05
      after_first_reach:
        description: approach "until_force" only - "stop" (default) ends the simulation at the first reach of 2a·p and measures that state (the study); "rest" then fixes the footing where it is and lets the packing come to rest (stage "relax"), and records the force that remains; "hold" then frees the footing (vertical translation only) under a constant applied force 2a·p for hold_round_trips times the round trip of the load's wave through the packing, measured in the run (stage "hold", yade/PROTOCOL.md), and measures that state
        type: string
        enum: [stop, rest, hold]
        default: stop
      hold_round_trips:
        description: after_first_reach "hold" only - how long the force is held, in round trips 2·t_cross of the load's wave, t_cross the time from the footing's first contact to the first change of the floor's vertical force by 1 % of 2a·p (measured in each run; the hold waits for it if it has not come by the first reach)
        type: number
        exclusiveMinimum: 0
        default: 4.0
      ramp_time:
        description: approach "load" only - time (s) over which the applied force rises linearly to 2a·p
        type: number
        minimum: 0
        default: 0.5
      after_ramp:
        description: approach "load" only - "rest" (default) holds the applied force at 2a·p until the packing is at rest; "stop" ends the simulation at the first step at which the ramp has reached 2a·p (after ramp_time) and measures that state
        type: string
        enum: [rest, stop]
        default: rest
      footing_friction_deg:
        description: friction angle of the footing's own material (degrees); a footing-grain contact takes the smaller of it and φ₁ (YADE Ip2_FrictMat_FrictMat_FrictPhys), so 0 is a smooth footing; absent = friction_deg (φ₁ on every contact, walls included, as the study does)
        type: number
        minimum: 0
        maximum: 89
      max_speed:
        description: cap on the footing's downward/upward speed (m/s), keeps the push quasi-static (inertial number ≈ 0.005 at p = 44 kPa, 2a = 4.5 D)
        type: number
        exclusiveMinimum: 0
        default: 0.05
      approach_fraction:
        description: below approach_fraction × target force the footing pushes at max_speed (no contact yet, or the packing yields beneath it); above, the stiffness servo (servo_gain) takes over
        type: number
        minimum: 0
        maximum: 1
        default: 0.7
      servo_gain:
        description: footing displacement per step = servo_gain · (target − force) / (sum of footing contact k_n), capped by max_speed. On the same N = 5000 packing 0.5 ended the footing stage in 70 000 steps where 0.1 took 121 800, at the same final depth (Σk_n of the contacts overstates the stiffness of the yielding packing, so 0.1 crept at ~1 mm/s); 1.0 overshot the target by 21 % (docs/measurements/servo-gain.md)
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.5
      force_tolerance:
        description: relative footing-force error |F − 2a·p|/(2a·p) required for the stage to end
        type: number
        exclusiveMinimum: 0
        default: 0.005
      hold_fraction:
        description: servo hysteresis - once the force error is below hold_fraction × force_tolerance the footing holds still, and moves again only when the error exceeds force_tolerance (1 = no hysteresis)
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.3
      damping:
        description: NewtonIntegrator local damping during the footing stage
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.2
      max_time:
        description: cap on the footing stage's simulated time (s); reaching it exits 4 (not converged)
        type: number
        exclusiveMinimum: 0
        default: 10.0
  equilibrium:
    description: static-equilibrium test, evaluated every check_interval steps in every stage
    type: object
    additionalProperties: false
    default: {}
    properties:
      unbalanced_force:
        description: YADE unbalancedForce() (mean resultant on grains / mean contact force) must be below this
        type: number
        exclusiveMinimum: 0
        default: 0.01
      kinetic_energy:
        description: kinetic energy / (total weight · D) must be below this (1e-6 ≈ rms speed 0.4 mm/s at D = 1 cm)
        type: number
        exclusiveMinimum: 0
        default: 1.0e-6
      check_interval:
        description: steps between equilibrium and guard checks
        type: integer
        minimum: 1
        default: 200
  guards:
    description: stop at once (exit 3) on NaN/inf, runaway energy, a grain leaving the box, excessive overlap
    type: object
    additionalProperties: false
    default: {}
    properties:
      max_overlap_ratio:
        description: largest allowed contact penetration / smaller radius
        type: number
        exclusiveMinimum: 0
        default: 0.1
      energy_factor:
        description: kinetic energy may not exceed this × the energy put in (initial potential energy + footing work bound)
        type: number
        exclusiveMinimum: 0
        default: 1.0
  progress_interval_s:
    description: "YADE's own default interval (s) between progress lines, for a scene config without the key. Not a scene setting: the workflow never writes it into scene.json (set yade.progress_interval_s)"
    type: number
    exclusiveMinimum: 0
    default: 10.0
  testing:
    description: test-only knobs; never set in a production config
    type: object
    additionalProperties: false
    default: {}
    properties:
      dt_factor:
        description: multiplies the time step (e.g. 50 forces a blow-up for the guard tests)
        type: number
        exclusiveMinimum: 0
        default: 1.0
