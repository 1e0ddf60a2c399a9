"""Per-run extraction (rule `extract`): run file → JSON extract (workflow/DATASET.md)."""
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from granular.extraction import extract_run  # noqa: E402
from granular.runfile import read_run  # noqa: E402

run = read_run(snakemake.input.run)  # noqa: F821
extract = extract_run(run, snakemake.params.measurement, snakemake.params.simulation)  # noqa: F821
tmp = Path(snakemake.output[0] + ".tmp")  # noqa: F821
tmp.write_text(json.dumps(extract))
tmp.replace(snakemake.output[0])  # noqa: F821
