"""Case 2 footing: a rigid box on the free surface, servo-pushed to the target force 2a·p, held."""
import math

from yade import O, utils

import stages


class Footing:
    def __init__(self, scene):
        load = scene.cfg["loading"]
        self.half_width = load["footing_width"] / 2
        self.target = load["footing_width"] * load["surface_load"]
        thick = load["footing_thickness"]
        self.half_thick = thick / 2
        bottom = surface_under(scene, self.half_width)
        self.id = O.bodies.append(utils.box((0, 0, bottom + self.half_thick),
                                            (self.half_width, scene.cfg["mean_diameter"], self.half_thick),
                                            fixed=True, material=O.materials[1]))
        scene.boundary_ids["footing"] = self.id
        self.history = []
        self.holding = False
        self.load = load

    def bottom(self):
        return O.bodies[self.id].state.pos[2] - self.half_thick

    def force(self):
        f = O.forces.f(self.id)
        return f[0], f[2]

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
            speed = cap            # no contact yet, or the packing yields under the footing: push on
        else:
            speed = self.load["servo_gain"] * (self.target - fz) / stiffness / O.dt
        O.bodies[self.id].state.vel = (0, 0, -max(-cap, min(cap, speed)))

    def describe(self):
        """Progress-line suffix: load against target, footing bottom, servo state."""
        return (f" footing_force/target={self.force()[1] / self.target:.4f} footing_bottom={self.bottom():.4f}m"
                f" servo={'hold' if self.holding else 'push'}")

    def summary(self):
        tail = self.history[-max(1, len(self.history) // 10):]
        fx, fz = self.force()
        return {"width": 2 * self.half_width, "x_center": O.bodies[self.id].state.pos[0],
                "bottom_h": self.bottom(), "force": [fx, fz], "target_force": self.target,
                "force_history": {"n": len(self.history), "min": min(self.history),
                                  "max": max(self.history), "mean_last_10pct": sum(tail) / len(tail)}}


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
    foot = scene.footing = Footing(scene)
    scene.energy_input += foot.target * scene.cloud_height
    O.engines[-1].damping = scene.cfg["loading"]["damping"]
    tol = scene.cfg["loading"]["force_tolerance"]

    def done(state):
        return abs(foot.force()[1] - foot.target) < tol * foot.target and stages.at_rest(scene, state)

    stages.run_stage(scene, "footing", scene.cfg["loading"]["max_time"], done,
                     each_step=foot.step)
