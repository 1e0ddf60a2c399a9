"""Case 2 footing: a rigid box on the free surface, brought to the target force 2a·p.

Three approaches (`loading.approach`):
- "until_force": the study's protocol. A kinematic box moved down at a set `push_speed` from the
  free surface; the stage ends at the first step at which the vertical force on it reaches 2a·p,
  with no wait for rest, and that state is the one measured (`FirstReach`). With
  `after_first_reach: rest` the box is then fixed where it is and the packing relaxes to rest
  under it; the force that remains is what the run records.
- "push": a fixed (kinematic) box whose velocity is set after every step: `max_speed` below
  `approach_fraction` · target, then a stiffness-scaled servo with hysteresis (`Pusher`), held at
  2a·p until the packing is at rest (at the study's load a bearing failure, docs/measurements/footing-fast.md).
- "load": a free rigid body (only vertical translation) under a downward force ramped linearly from
  0 to the target in `ramp_time`, then held (`Loader`). At rest the grains carry exactly the applied
  force, so no servo is needed; the packing, not a set speed, decides how fast the footing sinks.
"""

import math

import measure
import scene_config
import stages
from yade.wrapper import FrictMat

from yade import O, utils

WAVE_FRACTION = 0.01  # the floor has felt the footing's load once its force changed by this × 2a·p


class FootingBody:
    """The footing in YADE: its box body on the free surface, the force on it and its history; the
    three approaches below move it. (The footing as a config value is granular.scene.Footing.)"""

    dynamic = False  # a kinematic box: YADE's unbalanced force and kinetic energy ignore it

    def __init__(self, scene):
        load = scene.cfg["loading"]
        self.load = load
        self.half_width = load["footing_width"] / 2
        self.target = scene_config.target_force(load["footing_width"], load["surface_load"])
        self.half_thick = load["footing_thickness"] / 2
        self.start_bottom = surface_under(scene, self.half_width)
        self.friction_deg = load.get("footing_friction_deg", load["friction_deg"])
        material = O.materials.append(
            FrictMat(
                label="footing",
                young=scene.cfg["young_modulus"],
                poisson=scene.cfg["stiffness_ratio"],
                density=scene.cfg["density"],
                frictionAngle=math.radians(self.friction_deg),
            )
        )
        self.id = O.bodies.append(
            utils.box(
                (0, 0, self.start_bottom + self.half_thick),
                (self.half_width, scene.cfg["mean_diameter"], self.half_thick),
                fixed=True,
                material=material,
            )
        )
        scene.boundary_ids["footing"] = self.id
        self.history = []
        self.holding = False
        self.iter0, self.hold_iter = O.iter, None  # hold_iter: first step in "hold" (the approach ends)

    def bottom(self):
        return O.bodies[self.id].state.pos[2] - self.half_thick

    def force(self):
        f = O.forces.f(self.id)
        return f[0], f[2]

    def describe(self):
        """Progress-line suffix: load against target, footing bottom, controller state."""
        return (
            f" footing_force/target={self.force()[1] / self.target:.4f} footing_bottom={self.bottom():.4f}m"
            f" settlement={self.start_bottom - self.bottom():.4f}m servo={self.state()}"
        )

    def state(self):
        return "hold" if self.holding else "push"

    def note_hold(self):
        """Called after every step: the approach ends at the first step in "hold"."""
        if self.hold_iter is None and self.state() == "hold":
            self.hold_iter = O.iter

    def summary(self):
        tail = self.history[-max(1, len(self.history) // 10) :] or [float("nan")]
        fx, fz = self.force()
        return {
            "width": 2 * self.half_width,
            "x_center": O.bodies[self.id].state.pos[0],
            "bottom_h": self.bottom(),
            "thickness": 2 * self.half_thick,
            "start_bottom_h": self.start_bottom,
            "settlement": self.start_bottom - self.bottom(),
            "approach": self.load["approach"],
            "friction_deg": self.friction_deg,
            "force": [fx, fz],
            "target_force": self.target,
            "approach_steps": (O.iter if self.hold_iter is None else self.hold_iter) - self.iter0,
            "hold_steps": 0 if self.hold_iter is None else O.iter - self.hold_iter,
            "force_history": {
                "n": len(self.history),
                "min": min(self.history, default=float("nan")),
                "max": max(self.history, default=float("nan")),
                "mean_last_10pct": sum(tail) / len(tail),
            },
        }


class Pusher(FootingBody):
    """Kinematic footing moved by setting its velocity after every step."""

    def step(self):
        """Velocity for the next step. Below approach_fraction · target (no contact yet, or the packing
        yielding under the footing) it pushes at max_speed: the stiffness servo alone moved only a
        fraction of the elastic error per step and crept down at a few mm/s while the grains flowed
        beneath. Above, hysteresis: the servo pushes (gain·(target − F)/Σk_n per step,
        capped by max_speed) until F is within hold_fraction · force_tolerance of the target, then
        holds the footing still until F leaves the force_tolerance band. Holding stops the servo
        feeding energy in, so the packing can come to rest; re-aiming at the centre of the band leaves
        room for the creep of the packing beneath."""
        fz = self.force()[1]
        self.history.append(fz)
        error = abs(self.target - fz) / self.target
        tol = self.load["force_tolerance"]
        if self.holding and error < tol or error < self.load["hold_fraction"] * tol:
            self.holding = True
            O.bodies[self.id].state.vel = (0, 0, 0)
            return
        self.holding = False
        stiffness = sum(i.phys.kn for i in O.interactions.withBody(self.id) if i.isReal)
        cap = self.load["max_speed"]
        if stiffness == 0 or fz < self.load["approach_fraction"] * self.target:
            speed = cap  # no contact yet, or the packing yields under the footing: push on
        else:
            speed = self.load["servo_gain"] * (self.target - fz) / stiffness / O.dt
        O.bodies[self.id].state.vel = (0, 0, -max(-cap, min(cap, speed)))


class FirstReach(FootingBody):
    """Kinematic footing moved down at `push_speed` until the first step whose vertical force is at
    least 2a·p. `reached` holds that step's state (force, the step before's force, base, settlement,
    kinetic energy, unbalanced force); afterwards the footing stays where it is."""

    def __init__(self, scene):
        super().__init__(scene)
        self.scene = scene
        self.reached = None
        self.wave = WaveClock(scene, self.target)
        self.perm_z = 0.0  # the applied force once freed (after_first_reach "hold"), z, N/m
        O.bodies[self.id].state.vel = (0, 0, -self.load["push_speed"])

    def force(self):
        """Force by the grains on the footing (YADE's total less the applied force once freed)."""
        f = O.forces.f(self.id)
        return f[0], f[2] - self.perm_z

    def state(self):
        if self.dynamic:
            return "hold"
        return "fixed" if self.reached else "push"

    def record_force(self):
        """After every step of the relaxation or the hold: the force history and the wave clock."""
        self.history.append(self.force()[1])
        self.wave.step(self.history[-1])

    def free(self):
        """after_first_reach "hold": the footing becomes a free rigid body (vertical translation
        only, mass ρ_s·2a·thickness) moving on at push_speed, under a constant applied force 2a·p
        (a permanent force, less its own weight, which gravity adds)."""
        body = O.bodies[self.id]
        body.dynamic = True
        mass = self.scene.cfg["density"] * 2 * self.half_width * 2 * self.half_thick
        body.state.mass = mass
        inertia = mass * (self.half_width**2 + self.half_thick**2) / 3
        body.state.inertia = (inertia, inertia, inertia)
        body.state.blockedDOFs = "xyXYZ"
        body.state.vel = (0, 0, -self.load["push_speed"])
        self.perm_z = -(self.target - mass * self.scene.cfg["gravity"])
        O.forces.setPermF(self.id, (0, 0, self.perm_z))
        self.dynamic = True  # measure.sample: the grains' own unbalanced force
        self.hold_t0 = O.time

    def step(self):
        """After every step: True at the first step whose force reaches the target (the footing is
        then fixed: velocity 0)."""
        fx, fz = self.force()
        self.history.append(fz)
        self.wave.step(fz)
        if self.reached is not None or fz < self.target:
            return False
        O.bodies[self.id].state.vel = (0, 0, 0)
        sample = measure.sample(self.scene)
        self.hold_iter = O.iter
        self.reached = {
            "iter": O.iter,
            "steps": O.iter - self.iter0,
            "time": O.time,
            "force": [fx, fz],
            "force_previous_step": self.history[-2] if len(self.history) > 1 else float("nan"),
            "bottom_h": self.bottom(),
            "settlement": self.start_bottom - self.bottom(),
            "kinetic_energy": sample["kinetic_energy"],
            "unbalanced_force": sample["unbalanced_force"],
        }
        return True

    def summary(self):
        out = super().summary()
        out["push_speed"] = self.load["push_speed"]
        out["after_first_reach"] = self.load["after_first_reach"]
        out["first_reach"] = self.reached
        out["wave"] = self.wave.summary()
        if self.dynamic:  # after_first_reach "hold"
            out["hold"] = {
                "round_trips": self.load["hold_round_trips"],
                "time": O.time - self.hold_t0,
                "applied_force": self.target,
            }
        return out


class WaveClock:
    """The time the footing's load needs to cross the packing, measured in the run: from the first
    step with a footing force > 0 to the first step at which the floor's vertical force has changed
    by WAVE_FRACTION of 2a·p from its value at the footing stage's start (the packing at rest)."""

    def __init__(self, scene, target):
        self.floor = [scene.boundary_ids["floor"]] + list(scene.floor_grains["id"])  # wall + a rough floor's disks
        self.floor0 = None  # the floor's force at the stage's first step (a loaded deposit has no forces before it)
        self.threshold = WAVE_FRACTION * target
        self.contact_time = self.arrival_time = None

    def floor_force(self):
        return sum(O.forces.f(i)[2] for i in self.floor)

    def step(self, footing_force):
        if self.floor0 is None:
            self.floor0 = self.floor_force()
        if self.contact_time is None:
            if footing_force > 0:
                self.contact_time = O.time
            return
        if self.arrival_time is None and abs(self.floor_force() - self.floor0) > self.threshold:
            self.arrival_time = O.time

    def crossing(self):
        """t_cross (s), or None before the floor has felt the load."""
        if self.arrival_time is None:
            return None
        return self.arrival_time - self.contact_time

    def summary(self):
        return {"contact_time": self.contact_time, "arrival_time": self.arrival_time, "crossing_time": self.crossing()}


class Loader(FootingBody):
    """Free rigid footing (vertical translation only, mass ρ_s · 2a · thickness) under a downward
    force ramped from 0 to the target over `ramp_time` s, a permanent force in YADE's container.
    Gravity acts on the footing too, so the applied force is the target minus its own weight."""

    dynamic = True

    def __init__(self, scene):
        super().__init__(scene)
        body = O.bodies[self.id]
        body.dynamic = True
        mass = scene.cfg["density"] * 2 * self.half_width * 2 * self.half_thick
        body.state.mass = mass
        inertia = mass * (self.half_width**2 + self.half_thick**2) / 3
        body.state.inertia = (inertia, inertia, inertia)
        body.state.blockedDOFs = "xyXYZ"
        self.weight = mass * scene.cfg["gravity"]
        self.t0 = O.time
        self.perm_z = 0.0  # the permanent force last set on the footing (z, N/m)

    def force(self):
        """Force by the grains on the footing: YADE's total minus the permanent applied force."""
        f = O.forces.f(self.id)  # (O.forces.permF segfaults before the first setPermF)
        return f[0], f[2] - self.perm_z

    def applied(self):
        ramp = self.load["ramp_time"]
        return self.target * min(1.0, (O.time - self.t0) / ramp) if ramp > 0 else self.target

    def ramped(self):
        return O.time - self.t0 >= self.load["ramp_time"]

    def state(self):
        return "hold" if self.ramped() else "ramp"

    def step(self):
        self.history.append(self.force()[1])
        self.perm_z = -(self.applied() - self.weight)
        O.forces.setPermF(self.id, (0, 0, self.perm_z))


def surface_under(scene, half_width):
    """Highest grain point under |x| ≤ a (a grain overhanging the edge counts by its cap)."""
    top = 0.0
    for i in scene.grain_ids:
        p, r = O.bodies[i].state.pos, scene.radius[i]
        dx = max(0.0, abs(p[0]) - half_width)
        if dx < r:
            top = max(top, p[2] + math.sqrt(r * r - dx * dx))
    return top


def footing_stage(scene):
    approach = scene.cfg["loading"]["approach"]
    if scene_config.until_force(approach):
        first_reach_stage(scene)
        return
    kind = Loader if approach == "load" else Pusher
    foot = scene.footing = kind(scene)
    scene.energy_input += foot.target * scene.cloud_height
    scene.newton.damping = scene.cfg["loading"]["damping"]
    tol = scene.cfg["loading"]["force_tolerance"]

    def done(state):
        loaded = abs(foot.force()[1] - foot.target) < tol * foot.target
        return loaded and (kind is Pusher or foot.ramped()) and stages.at_rest(scene, state)

    stop_at_ramp = kind is Loader and scene.cfg["loading"]["after_ramp"] == "stop"

    def each_step():
        foot.step()
        foot.note_hold()
        return stop_at_ramp and foot.ramped()  # after_ramp "stop": this step's state is the measured one

    stages.run_stage(scene, "footing", scene.cfg["loading"]["max_time"], done, each_step=each_step)


def first_reach_stage(scene):
    """Approach "until_force": stage "footing" ends at the first reach of 2a·p (a cap of max_time
    without it exits not converged); with `after_first_reach: rest` a stage "relax" follows, the
    footing fixed, until the packing is at rest, and its force then is the run's footing force."""
    foot = scene.footing = FirstReach(scene)
    scene.energy_input += foot.target * scene.cloud_height
    scene.newton.damping = scene.cfg["loading"]["damping"]
    max_time = scene.cfg["loading"]["max_time"]
    stages.run_stage(scene, "footing", max_time, lambda state: False, each_step=foot.step)
    after = scene.cfg["loading"]["after_first_reach"]
    if after == "hold":
        hold_stage(scene, foot)
    if after == "rest":

        def at_rest(state):
            return stages.at_rest(scene, state)

        stages.run_stage(scene, "relax", max_time, at_rest, each_step=foot.record_force)


def hold_stage(scene, foot):
    """after_first_reach "hold": stage "hold" frees the footing under 2a·p (FirstReach.free) and
    ends at the first step hold_round_trips × 2·t_cross after the first reach, t_cross this run's
    wave crossing time (WaveClock); if the floor has not felt the load yet the hold runs on until
    it has. The cap is loading.max_time."""
    foot.free()
    trips = scene.cfg["loading"]["hold_round_trips"]

    def each_step():
        foot.record_force()
        crossing = foot.wave.crossing()
        return crossing is not None and O.time - foot.hold_t0 >= trips * 2 * crossing

    stages.run_stage(scene, "hold", scene.cfg["loading"]["max_time"], lambda state: False, each_step=each_step)
