"""Case 2 footing: a rigid box on the free surface, brought to the target force 2a·p, held.

Two approaches (`loading.approach`):
- "push": a fixed (kinematic) box whose velocity is set after every step: `max_speed` below
  `approach_fraction` · target, then a stiffness-scaled servo with hysteresis (`Pusher`).
- "load": a free rigid body (only vertical translation) under a downward force ramped linearly from
  0 to the target in `ramp_time`, then held (`Loader`). At rest the grains carry exactly the applied
  force, so no servo is needed; the packing, not a set speed, decides how fast the footing sinks.
"""

import math

import stages
from yade.wrapper import FrictMat

from yade import O, utils


class Footing:
    dynamic = False  # a kinematic box: YADE's unbalanced force and kinetic energy ignore it

    def __init__(self, scene):
        load = scene.cfg["loading"]
        self.load = load
        self.half_width = load["footing_width"] / 2
        self.target = load["footing_width"] * load["surface_load"]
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


class Pusher(Footing):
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


class Loader(Footing):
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
    kind = Loader if scene.cfg["loading"]["approach"] == "load" else Pusher
    foot = scene.footing = kind(scene)
    scene.energy_input += foot.target * scene.cloud_height
    scene.newton.damping = scene.cfg["loading"]["damping"]
    tol = scene.cfg["loading"]["force_tolerance"]

    def done(state):
        loaded = abs(foot.force()[1] - foot.target) < tol * foot.target
        return loaded and (kind is Pusher or foot.ramped()) and stages.at_rest(scene, state)

    def each_step():
        foot.step()
        foot.note_hold()

    stages.run_stage(scene, "footing", scene.cfg["loading"]["max_time"], done, each_step=each_step)
