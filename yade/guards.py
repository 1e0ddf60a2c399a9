"""Run-time guards (exit 3) and the not-converged stop (exit 4); messages name cause and stage."""

import math


class Stop(Exception):
    """Ends the scene with `code`; str() is the message printed and returned to the workflow."""

    def __init__(self, code, message, stage):
        super().__init__(f"{message} (stage {stage})")
        self.code, self.stage = code, stage


def guard_trip(cause, stage):
    return Stop(3, f"guard tripped: {cause}", stage)


def not_converged(stage, iterations, sim_time, state):
    return Stop(
        4,
        f"not converged: no static equilibrium after {sim_time:.4g} s simulated "
        f"({iterations} iterations; cap max_time) "
        f"(unbalanced force {state['unbalanced_force']:.3g}, "
        f"kinetic energy ratio {state['ke_ratio']:.3g})",
        stage,
    )


def check(scene, state, stage):
    """Raise a guard Stop if the state sampled at a check is unphysical."""
    ke = state["kinetic_energy"]
    if not math.isfinite(ke) or not all(map(math.isfinite, state["extent"])):
        raise guard_trip("NaN/inf in kinetic energy or positions", stage)
    limit = scene.cfg["guards"]["energy_factor"] * scene.energy_input
    if ke > limit:
        raise guard_trip(
            f"kinetic energy {ke:.3g} J/m grows without bound (above {limit:.3g} J/m, the energy put into the system)",
            stage,
        )
    x_min, x_max, z_min, z_max = state["extent"]
    half = scene.cfg["box_width"] / 2
    if x_min < -half or x_max > half or z_min < 0 or z_max > scene.ceiling:
        raise guard_trip(
            f"a grain left the box (centres span x {x_min:.4g}..{x_max:.4g}, h {z_min:.4g}..{z_max:.4g} m)", stage
        )
    ratio, allowed = state["max_overlap_ratio"], scene.cfg["guards"]["max_overlap_ratio"]
    if ratio > allowed:
        raise guard_trip(f"overlap/radius {ratio:.3g} above the limit {allowed:g}", stage)
