"""Rule plot_independence: independence.json → the correlation and the measured-frame figures."""

import json

from granular.figures import band_correlation
from granular.io.snakemake_job import start


def main(sm):
    start(sm)
    with open(sm.input.json) as f:
        result = json.load(f)
    band_correlation.correlation_figure(result["scenes"], sm.output.correlation)
    band_correlation.frame_figure(result["scenes"], sm.output.frame)


main(snakemake)
