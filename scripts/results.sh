#!/usr/bin/env bash
# Regenerates every measured result of the issues and assembles docs/RESULTS.md:
#   docs/results/foundation.md  (issue 2: round trips, FK cost, gait cycles)
#   docs/results/gp.md          (issue 3: GPLVM / GPDM / B-GPDM learning and generalisation, speed)
#   docs/results/track.md       (issue 4: tracking table, targets, occlusion, leave-one-subject-out, speed)
#   docs/results/generalise.md  (issue 9: the user's defaults on new people, proportions, several priors)
#   docs/results/pca.md         (issue 5: PCA motion models)
#   docs/results/multiview.md   (issue 11: several calibrated cameras, triangulation, on the real 4-view capture)
#   docs/results/cues.md        (issue 11: image cues, Fig. 4.19 as a measurement: joints vs joints + silhouette)
#   docs/results/stereo.md      (issue 11: the stereo term on a rendered camera pair, GP and PCA priors)
#   docs/results/video_cues.md  (issue 11: track-video --cues silhouette, flow, stereo on the real capture)
# Usage: bash scripts/results.sh [--quick]   (--quick: tracking headline figures only)
# Takes roughly half an hour on a 2-core machine; needs the bundled data (PRIORTRACK_DATA).
# The experiments' shared settings (training sets, subsampling, iterations) are scripts/experiments.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_BENCHMARKS=ON >/dev/null
cmake --build build -j"$(nproc)"
# bench_gp once more, compiled for this CPU (-march=native), reported beside the portable build.
cmake -S . -B build-native -G Ninja -DCMAKE_BUILD_TYPE=Release -DPRIORTRACK_NATIVE=ON -DBUILD_TESTING=OFF >/dev/null
cmake --build build-native -j"$(nproc)" --target bench_gp
export PRIORTRACK_BENCH_GP_NATIVE="$PWD/build-native/bench/bench_gp"
source scripts/data_root.sh  # PRIORTRACK_DATA, default ../shared/data
python3 scripts/foundation/results_foundation.py --build build
bash scripts/results_gp.sh
python3 scripts/track/results_track.py --build build "$@"
python3 scripts/track/results_generalise.py --build build
bash scripts/results_pca.sh
/usr/bin/python3 scripts/python/results_python.py --build build
/usr/bin/python3 scripts/scale/results_scale.py --build build
bash scripts/fuzz.sh || echo "results: fuzz.sh reports crashes: see docs/results/health.md" >&2  # issue 12
/usr/bin/python3 scripts/video/results_video.py --build build  # issue 10
/usr/bin/python3 scripts/video/results_rendered.py --build build  # issue 10: a rendered video, pixels to BVH
/usr/bin/python3 scripts/track/results_multiview.py --build build  # issue 11
python3 scripts/track/results_cues.py --build build  # issue 11: image cues (Fig. 4.19)
python3 scripts/track/results_stereo.py --build build  # issue 11: stereo clouds (ch. 4.4)
/usr/bin/python3 scripts/video/results_video_cues.py --build build  # issue 11: track-video --cues on the real capture
python3 scripts/assemble_results.py
