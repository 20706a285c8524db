#!/usr/bin/env bash
# scripts/data_root.sh — the one place the scripts take the bundled-data default from
# (the library's is core/data_path.h: the same ../shared/data beside the repository).
# Source it: it sets PRIORTRACK_DEFAULT_DATA and, unless PRIORTRACK_DATA is already set,
# exports PRIORTRACK_DATA to that default. PRIORTRACK_DATA_EXPLICIT is 1 when the caller had
# set PRIORTRACK_DATA itself, 0 otherwise.
PRIORTRACK_DEFAULT_DATA="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/../shared/data"
if [[ -d "$PRIORTRACK_DEFAULT_DATA" ]]; then
  PRIORTRACK_DEFAULT_DATA="$(cd "$PRIORTRACK_DEFAULT_DATA" && pwd)"
fi
if [[ -n "${PRIORTRACK_DATA:-}" ]]; then
  PRIORTRACK_DATA_EXPLICIT=1
else
  PRIORTRACK_DATA_EXPLICIT=0
  export PRIORTRACK_DATA="$PRIORTRACK_DEFAULT_DATA"
fi
