"""Rule plot_bands: <scene>/band_tests.json → figures/band_ccdf.png (the pooled band samples' CCDFs)."""

import json

from granular.figures import bands
from granular.io.snakemake_job import start


def main(sm):
    start(sm)
    with open(sm.input.json) as f:
        result = json.load(f)
    bands.band_ccdf_figure(result, sm.output.figure)


main(snakemake)
