"""Rule plot_scene: PDFs, σ_zz(h) profile and error-vs-CPU-time figures of one scene."""

import json

import pandas as pd
import xarray as xr

from granular import analysis, figures
from granular.io.snakemake_job import start
from granular.scene import is_pooled


def main(sm):
    log = start(sm)
    with open(sm.input.analysis) as f:
        result = json.load(f)
    if result["n_ok"] == 0:  # every run failed: say so instead of plotting (failed_runs.csv lists why)
        text = f"{sm.wildcards.scene}: no successful run (failed seeds {result['failed_seeds']})"
        for path in (sm.output.pdfs, sm.output.profile, sm.output.convergence):
            figures.notice_figure(text, path)
        log.warning("%s", text)
        return
    with xr.open_dataset(sm.input.ensemble) as ds:
        ds.load()
    samples = {name: T for name, (_, _, T) in analysis.collect_samples(ds).items() if not is_pooled(name)}
    figures.pdf_figure(samples, result, sm.params.analysis["pdf_bins"], sm.output.pdfs)
    figures.profile_figure(result, sm.output.profile)
    figures.convergence_figure(pd.read_csv(sm.input.convergence), sm.wildcards.scene, sm.output.convergence)


main(snakemake)
