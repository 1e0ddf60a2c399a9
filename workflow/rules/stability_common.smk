# Helpers of workflow/rules/stability.smk: its targets for rule all, the knob-study scenes.

KNOB_PREFIX = "knob_"


def stability_targets():
    """The stability table, for rule all, when the config says its scenes are the matrix."""
    return [study_path("tables/stability.csv")] if config.get("stability_matrix") else []


def stability_keys(scene):
    """What the stability table reads of a scene: its case, its expected verdict and its physics."""
    cfg = scene_config(scene)
    return {key: cfg[key] for key in ("case", "expect", "simulation") if key in cfg}


def knob_scenes():
    return [scene for scene in SCENES if scene.startswith(KNOB_PREFIX)]


def knob_targets():
    """The knob study, for rule all, when the config has knob scenes (named knob_*)."""
    return [study_path("tables/knobs.csv"), study_path("figures/knobs.png")] if knob_scenes() else []
