#!/usr/bin/env bash
# scripts/results_gp.sh — regenerates docs/results/gp.md and docs/images/gp_*.png, the GP prior
# results of issue 3 (thesis ch. 5, 6.1, 7.1): GPLVM / GPDM / Balanced GPDM on the subject-07
# walks with held-out reconstruction errors, a multi-subject Balanced GPDM, samples, and the
# bench_gp timings. Runs only the CLI and the benchmark binary (scripts/gp/results.py). Training and
# test files and the models' options: scripts/experiments.json (walk07, iclone_cycles).
#
#   scripts/results_gp.sh [OUT.md]
#
# Environment: PRIORTRACK_BIN (default build/priortrack), PRIORTRACK_BENCH_GP (default
# <bin dir>/bench/bench_gp; configure with -DBUILD_BENCHMARKS=ON), PRIORTRACK_BENCH_GP_NATIVE
# (optional: bench_gp built with -DPRIORTRACK_NATIVE=ON, reported beside it), PRIORTRACK_DATA (default
# ../shared/data), GP_RESULTS_WORK (scratch folder for models, reports and sampled BVH files;
# default a fresh temporary folder), GP_RESULTS_ITERS (default 1000). Needs python3. About
# 5 minutes on a 2-core machine.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${PRIORTRACK_BIN:-$root/build/priortrack}"
bench="${PRIORTRACK_BENCH_GP:-$(dirname "$bin")/bench/bench_gp}"
source "$root/scripts/data_root.sh"  # PRIORTRACK_DATA, default ../shared/data
data="$PRIORTRACK_DATA"
work="${GP_RESULTS_WORK:-$(mktemp -d -t priortrack_gp_results.XXXXXX)}"
out="${1:-$root/docs/results/gp.md}"
for tool in "$bin" "$bench"; do
  [[ -x "$tool" ]] || { echo "results_gp.sh: $tool not found or not executable (build it first)" >&2; exit 1; }
done
[[ -d "$data/cmu/07" && -d "$data/cmu-bvh-iclone" ]] || {
  echo "results_gp.sh: bundled data not found at $data (set PRIORTRACK_DATA)" >&2; exit 1; }
exec python3 "$root/scripts/gp/results.py" --bin "$bin" --bench "$bench" --data "$(cd "$data" && pwd)" --out "$out" \
  --images "$root/docs/images" --work "$work" --iters "${GP_RESULTS_ITERS:-1000}" \
  --command "scripts/results_gp.sh${*:+ $*}" \
  ${PRIORTRACK_BENCH_GP_NATIVE:+--bench-native "$PRIORTRACK_BENCH_GP_NATIVE"}
