#!/usr/bin/env bash
# scripts/time_first_run.sh — issue 13's first-run measurement: clones this checkout into a scratch
# folder beside it (so ../shared/data resolves the same way), runs the README's first command
# (`bash scripts/demo.sh`) there and prints its wall time.
#
#   bash scripts/time_first_run.sh              Debian packages already installed stay (no apt time)
#   bash scripts/time_first_run.sh --fresh-apt  first REMOVES the libraries setup.sh installs that a
#                                               new machine lacks (Eigen, Ceres, nlohmann-json, CLI11,
#                                               OpenCV, pybind11, NumPy), autoremoves their
#                                               dependencies and empties apt's cache and lists, so the
#                                               timed run downloads and installs them as on a new
#                                               machine. Root only; it changes this machine.
set -euo pipefail
cd "$(dirname "$0")/.."
apt_note="packages already installed"
if [ "${1:-}" = "--fresh-apt" ]; then
  [ "$(id -u)" -eq 0 ] || { echo "time_first_run: --fresh-apt needs root" >&2; exit 2; }
  DEBIAN_FRONTEND=noninteractive apt-get remove -y -qq libeigen3-dev libceres-dev nlohmann-json3-dev libcli11-dev \
    libopencv-dev python3-pybind11 python3-numpy >/dev/null
  DEBIAN_FRONTEND=noninteractive apt-get autoremove -y -qq >/dev/null
  apt-get clean
  rm -rf /var/lib/apt/lists/*
  apt_note="apt download and install included"
elif (($#)); then
  echo "usage: bash scripts/time_first_run.sh [--fresh-apt]" >&2
  exit 2
fi
d=$(mktemp -d "$(dirname "$PWD")/first_run.XXXXXX")
trap 'rm -rf "$d"' EXIT
git clone -q . "$d"
start=$(date +%s)
(cd "$d" && bash scripts/demo.sh > "$d/demo.log" 2>&1) || { tail -20 "$d/demo.log" >&2; exit 1; }
secs=$(($(date +%s) - start))
grep -E "prior:|no prior" "$d/demo.log" || true
line="first run (clone -> bash scripts/demo.sh, $apt_note): ${secs} s on $(nproc) cores"
echo "$line"
# docs/results/first_run.md (assembled into docs/RESULTS.md by scripts/assemble_results.py).
cpu=$(grep -m1 "model name" /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
{
  echo "## First run (issue 13)"
  echo
  echo "Written by \`bash scripts/time_first_run.sh $*\` on $(date -u '+%Y-%m-%d %H:%M') UTC; $(nproc) cores, $cpu, Linux $(uname -r)."
  echo "The README's first command, \`bash scripts/demo.sh\`, on a fresh clone ($apt_note; the target is 5 minutes with apt on a 2-core machine):"
  echo
  echo "- **${secs} s** ($((secs / 60)) min $((secs % 60)) s) from the clone to the demo's last line"
  grep -E "prior:|no prior" "$d/demo.log" | sed 's/^/- /' || true
} > docs/results/first_run.md.tmp && mv docs/results/first_run.md.tmp docs/results/first_run.md
