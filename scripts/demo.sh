#!/usr/bin/env bash
# The main job on the built-in default: learn a Balanced GPDM from four bundled CMU walks of
# subject 07, synthesise 2D joint tracks of the held-out fifth walk with 2 px noise and a
# 1-second total occlusion, track it in 3D, and write the BVH, the metrics and two pictures.
# Everything lands in out/demo/. Data: $PRIORTRACK_DATA (default ../shared/data).
set -euo pipefail
cd "$(dirname "$0")/.."
# Only what the demo runs: the CLI and the libraries it links (the tests build everything).
bash scripts/build.sh priortrack_cli
source scripts/data_root.sh  # PRIORTRACK_DATA, default ../shared/data
D="$PRIORTRACK_DATA/cmu/07"
for f in 07_01 07_02 07_09 07_10 07_11; do
  [ -f "$D/$f.amc" ] || { echo "demo: $D/$f.amc not found; set PRIORTRACK_DATA to the folder holding cmu/" >&2; exit 1; }
done
P=build/priortrack
O=out/demo
mkdir -p "$O"
echo "== 1. the data"
$P info "$D/07_11.amc"
$P cycles "$D/07_11.amc"
echo "== 2. learn a Balanced GPDM (3-D latent space, exp-map poses, 30 Hz) from 07_01, 07_02, 07_09, 07_10"
$P learn --model bgpdm --latent-dim 3 --param expmap --subsample 4 --iters 300 \
  --report "$O/learn.json" --out "$O/walk.model" "$D/07_01.amc" "$D/07_02.amc" "$D/07_09.amc" "$D/07_10.amc"
$P plot --model "$O/walk.model" --out "$O/latent.png"
echo "== 3. synthesise the held-out walk 07_11: 9 joints, 2 px noise, every joint hidden in frames 30-59"
$P synth --mocap "$D/07_11.amc" --joints thesis9 --noise-px 2 --occlude 30:60 --no-global-motion \
  --subsample 4 --seed 1 --out "$O/obs.json" --truth-out "$O/truth.bvh"
echo "== 4. track it"
$P track --prior "$O/walk.model" --obs "$O/obs.json" --sigma-e 2 --out "$O/tracked.bvh" --report "$O/report.json" \
  --latent-csv "$O/tracked_latent.csv"
$P track --prior none --skeleton "$D/07_01.amc" --obs "$O/obs.json" --sigma-e 2 --out "$O/baseline.bvh" --no-view --quiet
echo "== 5. errors (mm, px, rad) against the truth"
$P eval --truth "$O/truth.bvh" --result "$O/tracked.bvh" --obs "$O/obs.json" --csv "$O/errors.csv" \
  --plot "$O/errors.png" --overlay "$O/overlay.png" --json > "$O/metrics.json"
$P eval --truth "$O/truth.bvh" --result "$O/baseline.bvh" --obs "$O/obs.json" --json > "$O/baseline_metrics.json"
python3 - "$O" <<'PY'
import json, sys
o = sys.argv[1]
m, b, r = (json.load(open(f"{o}/{n}.json")) for n in ("metrics", "baseline_metrics", "report"))
print(f"Balanced GPDM prior: mean 3D error {m['mpjpe_mm']:.1f} mm (median {m['median_mm']:.1f}, max {m['max_mm']:.1f}), "
      f"2D {m['reproj_px']:.2f} px, {r['tracked_fps']:.0f} frames/s, {r['failed_frames']} failed frames")
print(f"no prior (limits + smoothness): mean 3D error {b['mpjpe_mm']:.1f} mm")
PY
echo "== 6. a 3D view: tracked and true skeletons, the 2D observations, the latent space"
if ! $P view --motion "$O/tracked.bvh" --motion "$O/baseline.bvh" --truth "$O/truth.bvh" --obs "$O/obs.json" \
  --model "$O/walk.model" --latent-csv "$O/tracked_latent.csv" --out "$O/view.html"; then
  echo "demo: no view.html (three.js missing from the build: run npm ci in viewer/ and rebuild)" >&2
fi
echo "wrote $O/tracked.bvh, $O/metrics.json, $O/errors.csv, $O/errors.png, $O/overlay.png, $O/latent.png, $O/view.html"
