#!/usr/bin/env bash
# The paired floor study (docs/measurements/floor.md): flat against rough floor at the study's size,
# Case 2 (frictionless deposition to rest, then the default's footing: the first reach and the hold)
# and Case 1 (φ₀ = 30°), seeds 1..SEEDS per arm; then, as an explanation arm only, the flat floor at
# ΔD/D = 0.1 and 0.2 (Case 2, seeds 1..SPREAD_SEEDS). Every arm on this machine, in one run, paired by
# seed. Two YADE processes at a time (one per core, -j1), at nice 10.
#
#   [SKIP="<job> ..."] [ARMS="case2 case1 spread"] [FROM=results/default] [CASE2_SEEDS="9 10 1 2"]
#   bench/floor_study/run.sh <out dir> [SEEDS=12] [SPREAD_SEEDS=6]
#
# The code is frozen at the start: yade/ and bench/ of this checkout are copied to <out>/code, so the
# checkout can change while the study runs. Writes <out>/case2/<variant>/<seed>.npz (footing_protocols),
# <out>/case1/<floor>/<seed>.npz (yade/scene.py), <out>/logs/<job>.log, <out>/jobs.tsv (each job's
# start, end and exit code) and <out>/provenance.txt. Rerun to finish an interrupted study: finished
# run files are kept.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=$(realpath -m "$1")
seeds=${2:-12}
spread_seeds=${3:-6}
mkdir -p "$out/logs" "$out/case1/flat" "$out/case1/rough" "$out/case2"
if [ ! -d "$out/code" ]; then
    mkdir -p "$out/code"
    cp -r "$root/yade" "$root/bench" "$out/code/"
    mkdir -p "$out/code/workflow" && cp -r "$root/workflow/schemas" "$out/code/workflow/"
    {
        echo "commit $(git -C "$root" rev-parse HEAD) (dirty: $(git -C "$root" status --porcelain | wc -l) paths)"
        echo "started $(date -u +%FT%TZ) on $(hostname), $(nproc) cores, $(yade --version 2>/dev/null | head -1)"
        grep -m1 'model name' /proc/cpuinfo
    } > "$out/provenance.txt"
fi
code=$out/code
yade=(env "PYTHONPATH=$code/yade:$code/bench" unshare --net --map-root-user yade -n -x -j1)

jobs=()
# FROM=<a workflow run's results/<study>>: the Case 2 floor arm's flat packings continue from that
# run's Case 2 deposits where it has them (its case2/scene.json must deposit as the plan's flat
# deposition; footing_protocols.py checks it, and continues bit for bit), the rest deposit here
from=()
if [ -n "${FROM:-}" ]; then
    dirs=("$FROM"/deposits/*/)
    if [ ${#dirs[@]} != 1 ] || [ ! -f "$FROM/case2/scene.json" ]; then
        echo "FROM=$FROM: expected case2/scene.json and one deposits/<id>/ (Case 2's), found ${dirs[*]}" >&2
        exit 2
    fi
    from=("$(realpath "$FROM/case2/scene.json")" "$(realpath "${dirs[0]}")")
    echo "Case 2 flat deposits from ${from[*]}" >> "$out/provenance.txt"
fi
case2_job() {
    local extra=""; [ "$1" = floor ] && extra="${from[*]}"
    jobs+=("case2_$1_$2|${yade[*]} $code/bench/footing_protocols.py $code/bench/floor_study/case2_$1_plan.json $2 $out/case2 $extra")
}
case1_job() { jobs+=("case1_$1_$2|${yade[*]} $code/yade/scene.py $code/bench/floor_study/case1_$1.json $2 $out/case1/$1/$2.npz"); }
# ARMS sets the order (default: the cheap Case 1 arms first, a Case 1 packing costing about a tenth
# of a Case 2 deposition; then the Case 2 floor arms seed by seed; then the explanation arms)
for arm in ${ARMS:-case1 case2 spread}; do
    case $arm in
        case1) for s in $(seq 1 "$seeds"); do case1_job flat "$s"; case1_job rough "$s"; done ;;
        case2) for s in ${CASE2_SEEDS:-$(seq 1 "$seeds")}; do case2_job floor "$s"; done ;;
        spread) for s in $(seq 1 "$spread_seeds"); do case2_job spread "$s"; done ;;
        *) echo "ARMS: unknown arm '$arm' (case1, case2 or spread)" >&2; exit 2 ;;
    esac
done

run_job() {
    name=${1%%|*}; cmd=${1#*|}
    case " ${SKIP:-} " in *" $name "*) return 0 ;; esac  # SKIP: jobs another runner is still running
    case $name in
        case1_*) f=${name#case1_}; target="$out/case1/${f%_*}/${f##*_}.npz"; [ -f "$target" ] && return 0 ;;
    esac
    start=$(date +%s)
    nice -n 10 $cmd > "$out/logs/$name.log" 2>&1
    rc=$?
    printf '%s\t%s\t%s\t%s\n' "$name" "$start" "$(date +%s)" "$rc" >> "$out/jobs.tsv"
}
export -f run_job
export out SKIP
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} bash -c 'run_job "$@"' _ {}
echo "finished $(date -u +%FT%TZ)" >> "$out/provenance.txt"
