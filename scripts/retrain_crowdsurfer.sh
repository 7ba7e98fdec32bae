#!/usr/bin/env bash
# Retrain CrowdSurfer on the privileged expert's data (issue 20, item 2) and compare candidates.
#
#     bash scripts/retrain_crowdsurfer.sh    # from anywhere, after the README's set-up (`make`)
#
# Every step resumes: the training scripts continue from their checkpoints, the evaluations
# from their results folders (--resume), so rerunning after an interruption continues.
# Candidates differ in the number of latent codes L (2, as shipped before, and 4, shipped since
# 2026-12-19 as weights/crowdsurfer.pt); each pair of
# trainings runs side by side on one thread each (this machine has two cores). Nothing here
# touches the shipped weights: candidates are written under $OUT (default
# experiments/crowdsurfer_retrain, committed: checkpoints, curves, candidate weights, logs and the
# held-out runs; its README lists them) and copied by hand. The committed folder holds no
# crowdsurfer_L4.pt: that candidate was shipped, and planners/crowdsurfer/weights/crowdsurfer.pt
# is the one copy; a rerun writes it again from the _L4 checkpoints (leave that copy uncommitted).
#
# Held-out evaluation: seeds 100-102 (the experiments use 0-4), Cumberland and Lobby at 35 and
# 55 pedestrians without the global plan, each candidate paired against the shipped weights.
# Without the plan because with it the shipped weights already succeed in 97-100 % of the
# experiments' trials there, too close to the ceiling to tell candidates apart; without it they
# reach 46-93 % (docs/results.md, Table 1).
#
# DATA may name several folders, comma-separated. EVAL_WORLDS, FIRST_SEED and EVAL_PLAN set
# the held-out cells (EVAL_PLAN="" evaluates with the global plan). The retraining on env v0's
# data (issue 34) selects with the plan on seeds the experiments never use:
#   OUT=experiments/crowdsurfer_retrain_v0 LATENTS=4 FIRST_SEED=200 EVAL_PLAN= \
#   EVAL_WORLDS=lobby,cumberland,square \
#   DATA=data/crowdsurfer_oracle_v0_35,data/crowdsurfer_oracle_v0_55 bash scripts/retrain_crowdsurfer.sh
# VQ_ARGS, PIXELCNN_ARGS and EVAL_ARGS add arguments to each step (a single-valued option given
# again overrides; crowdnav-eval's --world and --peds add values instead). A smoke run of the
# whole script (about 3 minutes):
#   OUT=/tmp/cs_smoke LATENTS=2 VQ_ARGS="--epochs 1 --train-fraction 0.05" \
#   PIXELCNN_ARGS="--epochs 1 --train-fraction 0.02 --val-scenes 20 --val-best-of 5" \
#   EVAL_ARGS="--goals 1 --seeds 1" bash scripts/retrain_crowdsurfer.sh
set -euo pipefail

REPO=$(cd "$(dirname "$0")/.." && pwd)
PY=${PY:-python}
DATA=${DATA:-$REPO/data/crowdsurfer_oracle}
OUT=${OUT:-$REPO/experiments/crowdsurfer_retrain}
LATENTS=${LATENTS:-"2 4"}
mkdir -p "$OUT"
OUT=$(realpath "$OUT")
DATA=$(IFS=,; for d in $DATA; do realpath "$d"; done | paste -sd,)  # one folder or a comma list
# The held-out cells; the defaults are the committed folder's (below).
EVAL_WORLDS=${EVAL_WORLDS:-cumberland,lobby}
FIRST_SEED=${FIRST_SEED:-100}
EVAL_PLAN=${EVAL_PLAN:---no-global-plan}

# 1. VQ-VAE per L (about 5 min each on two threads with the first data set).
for L in $LATENTS; do
    $PY -m crowdnav_bench.planners.crowdsurfer.train_vqvae --data "$DATA" \
        --out-dir "$OUT" --num-latents "$L" --tag "_L$L" --threads 1 ${VQ_ARGS:-} \
        > "$OUT/vqvae_L$L.log" 2>&1 &
done
wait

# 2. Perception net + PixelCNN per L, each writing a candidate weight file. 8 epochs (now the
# script's default; it was 12): this data set is 1.44x the last one, so 8 epochs make about as
# many gradient steps as 12 did there, and the last prior's validation loss stopped falling at
# epoch 7.
for L in $LATENTS; do
    $PY -m crowdnav_bench.planners.crowdsurfer.train_pixelcnn --data "$DATA" \
        --out-dir "$OUT" --vqvae-tag "_L$L" --tag "_L$L" --threads 1 \
        --weights "$OUT/crowdsurfer_L$L.pt" --epochs 8 ${PIXELCNN_ARGS:-} \
        > "$OUT/pixelcnn_L$L.log" 2>&1 &
done
wait

# 3. Latency of the candidates (one thread; target: total median <= 25 ms).
for L in $LATENTS; do
    $PY "$REPO/benchmarks/bench_crowdsurfer.py" --weights "$OUT/crowdsurfer_L$L.pt" \
        | tee "$OUT/latency_L$L.txt"
done

# 4. Held-out evaluation, the shipped weights first, then each candidate paired against them.
# The committed eval_shipped/ holds the weights shipped before L = 4 (L = 2 on the earlier expert's
# data, commit d5b9064); a rerun resumes it, a fresh OUT evaluates today's shipped file.
evaluate() {  # name, extra crowdnav-eval arguments...
    local name=$1
    shift
    local resume=()
    [ -f "$OUT/eval_$name/sweep.json" ] && resume=(--resume)
    $PY -m crowdnav_bench.eval.cli \
        --planner crowdsurfer --world "$EVAL_WORLDS" --peds 35,55 --seeds 3 \
        --first-seed "$FIRST_SEED" $EVAL_PLAN --workers 2 --no-progress --out "$OUT/eval_$name" \
        "${resume[@]}" "$@" ${EVAL_ARGS:-}
}
evaluate shipped
for L in $LATENTS; do
    evaluate "L$L" --planner-option "weights=\"$OUT/crowdsurfer_L$L.pt\""
    $PY -m crowdnav_bench.eval.compare "$OUT/eval_L$L" "$OUT/eval_shipped" \
        | tee "$OUT/compare_L$L.txt"
done
