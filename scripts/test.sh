#!/usr/bin/env bash
# Builds priortrack and runs the whole GoogleTest suite through CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
export PRIORTRACK_DATA="${PRIORTRACK_DATA:-$(cd .. && pwd)/shared/data}"
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 600
