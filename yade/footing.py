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
        self.load = load

    def bottom(self):
        return O.bodies[self.id].state.pos[2] - self.half_thick

    def force(self):
        f = O.forces.f(self.id)
        return f[0], f[2]

    def step(self):
        """Velocity for the next step: gain·(target − F)/Σk_n per step, capped by max_speed; zero
        (the footing holds its position) while F is within force_tolerance of the target, so the
        servo stops feeding energy in once the load is reached and the packing can come to rest."""
        fz = self.force()[1]
        self.history.append(fz)
        if abs(self.target - fz) < self.load["force_tolerance"] * self.target:
            O.bodies[self.id].state.vel = (0, 0, 0)
            return
        stiffness = sum(i.phys.kn for i in O.interactions.withBody(self.id) if i.isReal)
        cap = self.load["max_speed"]
        speed = cap if stiffness == 0 else self.load["servo_gain"] * (self.target - fz) / stiffness / O.dt
        O.bodies[self.id].state.vel = (0, 0, -max(-cap, min(cap, speed)))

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

    stages.run_stage(scene, "footing", scene.cfg["loading"]["max_iterations"], done,
                     each_step=foot.step)
