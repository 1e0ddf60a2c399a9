"""Print results/<study>, the folder where `snakemake <these arguments>` writes (run.sh builds the
report there). The study is read as Snakemake reads the config: the files given with --configfile
(later ones override earlier ones), then `--config study=...`; with neither, config/config.yaml (the
Snakefile's default). Arguments that are not about the config are ignored.

    .venv/bin/python tools/results_dir.py --configfile config/smoke.yaml   # → results/smoke
"""

import argparse
import sys

import yaml

DEFAULT_CONFIG = "config/config.yaml"


def study_of(args):
    parser = argparse.ArgumentParser(add_help=False, allow_abbrev=False)
    parser.add_argument("--configfile", "--configfiles", nargs="+", action="extend", default=[])
    parser.add_argument("--config", "-C", nargs="*", action="extend", default=[])
    known, _ = parser.parse_known_args(args)
    study = None
    for path in known.configfile or ([] if known.config else [DEFAULT_CONFIG]):
        with open(path) as f:
            study = (yaml.safe_load(f) or {}).get("study", study)
    for item in known.config:
        key, _, value = item.partition("=")
        if key == "study":
            study = value.strip("'\"")
    if not study:
        sys.exit(
            f"tools/results_dir.py: no `study:` in {known.configfile or DEFAULT_CONFIG} "
            "(every config names its study: workflow/schemas/config.schema.yaml)"
        )
    return study


if __name__ == "__main__":
    print(f"results/{study_of(sys.argv[1:])}")
