#!/usr/bin/env bash
# The whole test suite (real YADE on tiny scenes, real Snakemake runs, a real one-node SLURM cluster),
# on two workers (pytest-xdist; TEST_WORKERS=1 for one). The tests that share a workflow run stay on
# one worker (tests/conftest.py). Extra arguments go to pytest, e.g.
#   ./test.sh -m quick     the quick tier: unit, oracle and schema tests, no YADE or Snakemake run
#   ./test.sh -k extract
set -euo pipefail
cd "$(dirname "$0")"
tools/install.sh test
exec .venv/bin/python -m pytest -ra -n "${TEST_WORKERS:-2}" --dist loadgroup "$@" tests
