"""Rule plot_independence: independence.json → the correlation and the measured-frame figures."""

import json

from granular import independence_figures
from granular.smk import start


def main(sm):
    start(sm)
    with open(sm.input.json) as f:
        result = json.load(f)
    independence_figures.correlation_figure(result["scenes"], sm.output.correlation)
    independence_figures.frame_figure(result["scenes"], sm.output.frame)


main(snakemake)
