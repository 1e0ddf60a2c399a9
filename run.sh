#!/usr/bin/env bash
# The study on the default config (config/config.yaml), on all cores, ending with its report
# results/<study>/report.html (results/default/report.html; the config's `study:` names the folder).
# Extra arguments go to snakemake, e.g. ./run.sh --configfile config/smoke.yaml (→ results/smoke/)
set -euo pipefail
cd "$(dirname "$0")"
tools/install.sh run
# A killed run leaves Snakemake's lock behind: lift it unless a Snakemake still works in the
# working directory (this folder, or the one given with --directory/-d).
workdir=$PWD
previous=
for arg in "$@"; do
    case "$previous" in --directory|-d) workdir=$(realpath -m "$arg") ;; esac
    case "$arg" in --directory=*) workdir=$(realpath -m "${arg#--directory=}") ;; esac
    previous=$arg
done
busy=0
for pid in $(pgrep -f 'bin/snakemake' || true); do
    [ "$(readlink "/proc/$pid/cwd" 2>/dev/null)" = "$workdir" ] && busy=$pid
done
# A second run on a results tree in use stops here, before it starts anything (no watcher, no job).
if [ "$busy" != 0 ]; then
    echo "run.sh: another run works in $workdir (Snakemake, pid $busy) and holds its lock," \
        "$workdir/.snakemake/locks/: wait for it to end, or stop it (kill $busy) and run ./run.sh again" \
        "(which lifts the lock a stopped run leaves)" >&2
    exit 1
fi
.venv/bin/snakemake --profile profiles/workstation "$@" --unlock >/dev/null 2>&1 || true
# the study's results: results/<study>/ of the config these arguments give (the report goes there)
results=$(.venv/bin/python tools/results_dir.py "$@")
# every 30 s (PROGRESS_INTERVAL_S), one line per running packing (scene, seed, stage, progress, wall
# time, time left) and one for the study (its CPU done and the time left): src/granular/io/progress/
.venv/bin/python -m granular.io.progress watch "$workdir/$results" ${PROGRESS_INTERVAL_S:+--interval "$PROGRESS_INTERVAL_S"} \
    --since "$(date +%s)" --parent $$ &
watcher=$!
trap 'kill "$watcher" 2>/dev/null || true' EXIT
.venv/bin/snakemake --profile profiles/workstation "$@"
kill "$watcher" 2>/dev/null || true
# the report into a temporary beside report.html, moved into place when complete (a full disk
# leaves no partial report.html), refused while a run holds the lock: tools/build_report.py
.venv/bin/python tools/build_report.py "$@"
.venv/bin/python -m granular.io.progress summary "$workdir/$results" || echo "run.sh: no summary (granular.io.progress failed)"
echo "run.sh: report at $workdir/$results/report.html"
