#!/usr/bin/env bash
# scripts/time_first_run.sh — issue 13's first-run measurement: clones this checkout into a scratch
# folder beside it (so ../shared/data resolves the same way), runs the README's first command
# (`bash scripts/demo.sh`) there and prints its wall time. Debian packages already installed are
# not reinstalled, so apt time is not included; run it on a fresh machine for the whole figure.
set -euo pipefail
cd "$(dirname "$0")/.."
d=$(mktemp -d "$(dirname "$PWD")/first_run.XXXXXX")
trap 'rm -rf "$d"' EXIT
git clone -q . "$d"
start=$(date +%s)
(cd "$d" && bash scripts/demo.sh > "$d/demo.log" 2>&1) || { tail -20 "$d/demo.log" >&2; exit 1; }
secs=$(($(date +%s) - start))
grep -E "prior:|no prior" "$d/demo.log" || true
echo "first run (clone -> bash scripts/demo.sh, packages already installed): ${secs} s on $(nproc) cores"
