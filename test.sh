#!/usr/bin/env bash
# The whole test suite (real YADE on tiny scenes, real Snakemake runs, a real one-node SLURM cluster).
# Extra arguments go to pytest, e.g. ./test.sh -k extract
set -euo pipefail
cd "$(dirname "$0")"
tools/install.sh test
exec .venv/bin/python -m pytest -ra "$@" tests
