# Helpers of workflow/rules/protocols.smk: the protocol study's scenes, checked, and its targets.


def protocol_scenes():
    return config.get("protocol_study", {}).get("scenes", [])


def check_protocol_study():
    """Every scene of protocol_study exists, is Case 2, shares the first one's deposition and seeds."""
    names = protocol_scenes()
    if not names:
        return
    for name in names:
        if name not in config["scenes"]:
            raise WorkflowError(
                f"protocol_study.scenes: {name!r} is not a scene of this config (scenes: {', '.join(SCENES)})"
            )
        if scene_deposition(name) is None:
            raise WorkflowError(f"protocol_study.scenes: {name!r} has no footing (simulation.loading): not Case 2")
    first = names[0]
    for name in names[1:]:
        if scene_deposition(name) != scene_deposition(first):
            raise WorkflowError(
                f"protocol_study.scenes: {name!r} and {first!r} do not share a deposition (their simulation "
                "blocks differ outside the footing's loading keys), so their packings are not the same"
            )
        if scene_config(name)["seeds"] != scene_config(first)["seeds"]:
            raise WorkflowError(f"protocol_study.scenes: {name!r} has other seeds than {first!r}")


check_protocol_study()


def protocol_targets():
    if not protocol_scenes():
        return []
    return [study_path(f) for f in ("tables/protocols.csv", "tables/protocol_steps.csv", "figures/protocols.png")]
