"""Rule plot_study: b against P over all (scene, point) pairs and the buried-frame curves."""

import json

from granular import figures
from granular.io.snakemake_job import start


def main(sm):
    start(sm)
    with open(sm.input.summary) as f:
        summary = json.load(f)
    m = {scene: res["n_ok"] for scene, res in summary["scenes"].items()}
    figures.bp_figure(summary["b_P"], sm.output.bp, m=m)
    src = summary["application_source"]
    figures.application_figure(
        summary["application"],
        sm.output.application,
        f"{src['scene']}:{src['point']} Σ_{src['component']}, M = {m.get(src['scene'], '?')} packings",
    )


main(snakemake)
