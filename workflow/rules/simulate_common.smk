# Helpers of workflow/rules/simulate.smk: the shared depositions of Case 2 scenes.
# A Case 2 scene runs in two jobs that meet at the deposited packing (yade/deposit.py): `deposit`
# (one per deposition and seed) and `simulate` (its footing stages). Scenes whose deposition
# identity is the same (yade/scene_config.deposition_identity: every simulation key but the
# footing stage's) share the deposit, so protocols are compared on identical packings and the
# deposition is paid once per seed.


def deposition_id(simulation):
    """The deposit folder's name: the first 16 hex digits of the deposition identity's hash."""
    identity = scene_module("scene_config").deposition_identity(simulation)
    return scene_module("runfile").config_hash(identity)[:16]


DEPOSITIONS = {
    deposition_id(scene_simulation(scene)): scene_module("scene_config").deposition_identity(scene_simulation(scene))
    for scene in SCENES
    if "loading" in scene_simulation(scene)
}


def scene_deposition(scene):
    """The scene's deposition id, or None (Case 1: one job does it all)."""
    sim = scene_simulation(scene)
    return deposition_id(sim) if "loading" in sim else None


def deposit_files(scene, seed):
    """{state, status} of the scene's deposit for a seed ({} in Case 1)."""
    dep = scene_deposition(scene)
    if dep is None:
        return {}
    return {
        "deposit": study_path(f"deposits/{dep}/{seed}.yade.gz"),
        "deposit_status": study_path(f"deposits/{dep}/{seed}.json"),
    }


def simulate_inputs(wildcards):
    return {
        "config": study_path(f"{wildcards.scene}/scene.json"),
        "scene": scene_script(),
        **deposit_files(wildcards.scene, wildcards.seed),
    }


def deposition_resource(deposition, name):
    """A deposit's limits: the largest of the scenes that share it."""
    users = [s for s in SCENES if scene_deposition(s) == deposition]
    return max(simulate_resource(s, name) for s in users)


def deposit_output(path):
    """A deposit is kept (yade.keep_deposits, the default) or temporary. A temporary one made again
    for one scene is new input to every scene that shares it, so Snakemake reruns them all."""
    return path if config["yade"]["keep_deposits"] else temp(path)
