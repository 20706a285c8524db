#!/usr/bin/env bash
# The main job on the built-in default: learn a Balanced GPDM from four bundled CMU walks of
# subject 07, synthesise 2D joint tracks of the held-out fifth walk with 2 px noise and a
# 1-second total occlusion, track it in 3D, and write the BVH, the metrics and two pictures.
# Everything lands in out/demo/. Data: $PRIORTRACK_DATA (default ../shared/data).
# The experiment (training and held-out files, model, latent dimension, parameterisation,
# subsampling, iterations) is `walk07` of scripts/experiments.json, read by scripts/experiments.py.
set -euo pipefail
cd "$(dirname "$0")/.."
# Only what the demo runs: the CLI and the libraries it links (the tests build everything).
bash scripts/build.sh priortrack_cli
source scripts/data_root.sh  # PRIORTRACK_DATA, default ../shared/data
exp_vars=$(python3 scripts/experiments.py shell walk07)  # EXP_TRAIN=(...), EXP_LEARN_ARGS=(...), ...
eval "$exp_vars"
HELD="${EXP_HELD_OUT[0]}"
for f in "${EXP_TRAIN[@]}" "$HELD"; do
  [ -f "$f" ] || { echo "demo: $f not found; set PRIORTRACK_DATA to the folder holding cmu/" >&2; exit 1; }
done
P=build/priortrack
O=out/demo
mkdir -p "$O"
echo "== 1. the data"
$P info "$HELD"
$P cycles "$HELD"
echo "== 2. learn a $EXP_MODEL_LABEL ($EXP_LATENT_DIM-D latent space, $EXP_PARAM_LABEL poses, $EXP_RATE_HZ Hz) from $EXP_TRAIN_NAMES"
$P learn "${EXP_LEARN_ARGS[@]}" \
  --report "$O/learn.json" --out "$O/walk.model" "${EXP_TRAIN[@]}"
$P plot --model "$O/walk.model" --out "$O/latent.png"
echo "== 3. synthesise the held-out walk $EXP_HELD_OUT_NAMES: 9 joints, 2 px noise, every joint hidden in frames 30-59"
$P synth --mocap "$HELD" --joints thesis9 --noise-px 2 --occlude 30:60 --no-global-motion \
  "${EXP_RATE_ARGS[@]}" --seed 1 --out "$O/obs.json" --truth-out "$O/truth.bvh"
echo "== 4. track it"
$P track --prior "$O/walk.model" --obs "$O/obs.json" --sigma-e 2 --out "$O/tracked.bvh" --report "$O/report.json" \
  --latent-csv "$O/tracked_latent.csv"
$P track --prior none --skeleton "$EXP_SKELETON" --obs "$O/obs.json" --sigma-e 2 --out "$O/baseline.bvh" --no-view --quiet
echo "== 5. errors (mm, px, rad) against the truth"
$P eval --truth "$O/truth.bvh" --result "$O/tracked.bvh" --obs "$O/obs.json" --csv "$O/errors.csv" \
  --plot "$O/errors.png" --overlay "$O/overlay.png" --json > "$O/metrics.json"
$P eval --truth "$O/truth.bvh" --result "$O/baseline.bvh" --obs "$O/obs.json" --json > "$O/baseline_metrics.json"
python3 - "$O" "$EXP_MODEL_LABEL" <<'PY'
import json, sys
o = sys.argv[1]
m, b, r = (json.load(open(f"{o}/{n}.json")) for n in ("metrics", "baseline_metrics", "report"))
print(f"{sys.argv[2]} prior: mean 3D error {m['mpjpe_mm']:.1f} mm (median {m['median_mm']:.1f}, max {m['max_mm']:.1f}), "
      f"2D {m['reproj_px']:.2f} px, {r['tracked_fps']:.0f} frames/s, {r['failed_frames']} failed frames")
print(f"no prior (limits + smoothness): mean 3D error {b['mpjpe_mm']:.1f} mm")
PY
echo "== 6. a 3D view: tracked and true skeletons, the 2D observations, the latent space"
if ! $P view --motion "$O/tracked.bvh" --motion "$O/baseline.bvh" --truth "$O/truth.bvh" --obs "$O/obs.json" \
  --model "$O/walk.model" --latent-csv "$O/tracked_latent.csv" --out "$O/view.html"; then
  echo "demo: no view.html (three.js missing from the build: run npm ci in viewer/ and rebuild)" >&2
fi
echo "wrote $O/tracked.bvh, $O/metrics.json, $O/errors.csv, $O/errors.png, $O/overlay.png, $O/latent.png, $O/view.html"
