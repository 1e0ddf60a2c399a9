#!/usr/bin/env bash
# The study on the default config (config/config.yaml), on all cores, ending with results/report.html.
# Extra arguments go to snakemake, e.g. ./run.sh --configfile config/smoke.yaml
set -euo pipefail
cd "$(dirname "$0")"
tools/install.sh run
# A killed run leaves Snakemake's lock behind: lift it unless a Snakemake still works in this folder.
busy=0
for pid in $(pgrep -f 'bin/snakemake' || true); do
    [ "$pid" != "$$" ] && [ "$(readlink "/proc/$pid/cwd" 2>/dev/null)" = "$PWD" ] && busy=1
done
[ "$busy" = 0 ] && .venv/bin/snakemake --profile profiles/workstation "$@" --unlock >/dev/null 2>&1 || true
.venv/bin/snakemake --profile profiles/workstation "$@"
.venv/bin/snakemake --profile profiles/workstation "$@" --report results/report.html
echo "run.sh: report at $(pwd)/results/report.html"
