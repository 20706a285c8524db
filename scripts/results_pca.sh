#!/usr/bin/env bash
# scripts/results_pca.sh — regenerates docs/results/pca.md, the PCA motion model results
# (thesis ch. 4 and 7.2.1.2): Q(d), sampled motions, tracking errors (window 3 and 5, thesis9
# and all joints), recognition (leave one cycle out), the generation cross-validation table,
# and the ch. 4.2.2 cost comparison with a particle filter. The subject-07 walks and the model's
# options: scripts/experiments.json (walk07_pca).
#
#   scripts/results_pca.sh [OUT.md]
#
# Environment: PRIORTRACK_BIN (default build/priortrack), PRIORTRACK_BENCH (default
# <bin dir>/bench/bench_pca_tracking; build with -DBUILD_BENCHMARKS=ON), PRIORTRACK_DATA
# (default ../shared/data). Needs python3. Takes about a minute on one core.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${PRIORTRACK_BIN:-$root/build/priortrack}"
bench="${PRIORTRACK_BENCH:-$(dirname "$bin")/bench/bench_pca_tracking}"
source "$root/scripts/data_root.sh"  # PRIORTRACK_DATA, default ../shared/data
data="$PRIORTRACK_DATA"
out="${1:-$root/docs/results/pca.md}"
for tool in "$bin" "$bench"; do
  [[ -x "$tool" ]] || { echo "results_pca.sh: $tool not found or not executable (build it first)" >&2; exit 1; }
done
[[ -d "$data/cmu/07" ]] || { echo "results_pca.sh: bundled data not found at $data (set PRIORTRACK_DATA)" >&2; exit 1; }
exec python3 "$root/scripts/pca/results.py" --bin "$bin" --bench "$bench" --data "$data" --out "$out" \
  --command "scripts/results_pca.sh${*:+ $*}"
