"""Rule summary: scene analyses + application (+ the decision trails of the scenes with a target) →
results/<study>/summary.json and tables/*.csv."""

import json

import pandas as pd

from granular import analysis
from granular.io.outputs import write_frame, write_json
from granular.io.snakemake_job import start


def main(sm):
    log = start(sm)
    scenes = {}
    for path in sm.input.scenes:
        with open(path) as f:
            res = json.load(f)
        scenes[res["scene"]] = res
    with open(sm.input.application) as f:
        app = json.load(f)
    summary = analysis.study_summary(scenes, app["rows"], sm.params.analysis["level"])
    summary["application_source"] = app["source"]
    summary["targets"] = {}  # the decision trail of every scene with a target
    for path in sm.input.targets:
        with open(path) as f:
            trail = json.load(f)
        summary["targets"][trail["scene"]] = {k: trail[k] for k in ("target", "stopped", "batches")}
    write_json(summary, sm.output.summary)
    write_frame(pd.DataFrame(analysis.component_rows(scenes)), sm.output.components)
    write_frame(pd.DataFrame(analysis.scene_rows(scenes)), sm.output.scenes)
    write_frame(pd.DataFrame(analysis.rotation_rows(scenes)), sm.output.rotation)
    write_frame(pd.DataFrame(analysis.driver_rows(scenes)), sm.output.k0_drivers)
    reg = summary["b_P"]["regression"]
    write_frame(pd.DataFrame(summary["b_P"]["points"]), sm.output.bp_points)
    write_frame(
        pd.DataFrame([{k: (json.dumps(v) if isinstance(v, list) else v) for k, v in reg.items()}]),
        sm.output.bp_regression,
    )
    log.info("b-P regression over %d points: %s", reg["n"], reg)


main(snakemake)
