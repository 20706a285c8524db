#!/usr/bin/env bash
# Configures and builds priortrack in ./build (Release). Used by the README commands and CI.
set -euo pipefail
cd "$(dirname "$0")/.."
# Optional arguments: the targets to build (the demo builds only priortrack_cli); none: all.
if (($#)); then bash scripts/setup.sh --build-only; else bash scripts/setup.sh; fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
if (($#)); then cmake --build build -j"$(nproc)" --target "$@"; else cmake --build build -j"$(nproc)"; fi
# `import priortrack` for /usr/bin/python3: a .pth file in its site-packages names the build's
# package folder (build/python/priortrack, built with the full build), when that is writable.
mkdir -p build/python
site="$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])' 2>/dev/null || true)"
if [ -n "$site" ] && { [ -w "$site" ] || { [ ! -e "$site" ] && [ -w "$(dirname "$site")" ]; }; }; then
  mkdir -p "$site" && echo "$(pwd)/build/python" > "$site/priortrack-build.pth"
else
  echo "build: cannot write to ${site:-the site-packages of /usr/bin/python3}: use PYTHONPATH=$(pwd)/build/python" >&2
fi
