#!/usr/bin/env bash
# Configures and builds priortrack in ./build (Release). Used by the README commands and CI.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
