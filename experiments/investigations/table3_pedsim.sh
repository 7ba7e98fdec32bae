#!/usr/bin/env bash
# Table 3's cell (Cumberland, 35 pedestrians, global plan, 5 seeds x 20 goals) with the `pedsim`
# reaction instead of the `attentive` crowd of env v1 (then the default): PRIEST at 2, 10 and 12
# iterations and CrowdSurfer, then CrowdSurfer paired against each. With that crowd every planner
# sat at 0.94-0.99 there, too close to the ceiling to rank them. (An investigation from before the
# standard env v0 made `pedsim` the default: experiments/table3_ablation.py now runs it.)
#
#     bash experiments/investigations/table3_pedsim.sh   # from anywhere, after the README's set-up
#
# Each sweep resumes (--resume) when its folder exists. About 22 min on two workers. Writes
# experiments/table3_pedsim/ (committed: the four sweeps and compare.txt; its README says more).
set -euo pipefail

REPO=$(cd "$(dirname "$0")/../.." && pwd)
PY=${PY:-python}
OUT=${OUT:-$REPO/experiments/table3_pedsim}
mkdir -p "$OUT"
OUT=$(realpath "$OUT")

evaluate() {  # name, planner, extra crowdnav-eval arguments...
    local name=$1 planner=$2
    shift 2
    local resume=()
    [ -f "$OUT/$name/sweep.json" ] && resume=(--resume)
    $PY -m crowdnav_bench.eval.cli \
        --planner "$planner" --world cumberland --peds 35 --seeds 5 --workers 2 --no-progress \
        --sim-option crowd.robot_reaction=pedsim --out "$OUT/$name" "${resume[@]}" "$@"
}
for it in 2 10 12; do
    evaluate "priest_${it}_it" priest --planner-option "iterations=$it"
done
evaluate crowdsurfer crowdsurfer
for it in 2 10 12; do
    $PY -m crowdnav_bench.eval.compare "$OUT/crowdsurfer" "$OUT/priest_${it}_it"
done | tee "$OUT/compare.txt"
