"""Rule plot_independence: independence.json → the correlation and the measured-frame figures."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from granular import independence_figures  # noqa: E402
from granular.smk import start  # noqa: E402

sm = snakemake  # noqa: F821
start(sm)
with open(sm.input.json) as f:
    result = json.load(f)
independence_figures.correlation_figure(result["scenes"], sm.output.correlation)
independence_figures.frame_figure(result["scenes"], sm.output.frame)
