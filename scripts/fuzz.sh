#!/usr/bin/env bash
# scripts/fuzz.sh — builds the libFuzzer targets (fuzz/) with Debian's clang and runs each for a
# fixed number of executions from the checked-in seed corpus, then writes the executions and
# crashes of each to docs/results/health.md; then mutates every kind of input file the CLI reads
# and runs the command that reads it (scripts/fuzz_cli.py, PRIORTRACK_FUZZ_CLI_RUNS runs, default
# 650, with the CLI of PRIORTRACK_CLI_BUILD, default build).
#
#   bash scripts/fuzz.sh [RUNS]          (RUNS: executions per target, default 1000000)
#
# Environment: PRIORTRACK_FUZZ_BUILD (default build-fuzz), PRIORTRACK_FUZZ_TARGETS (default all
# five), PRIORTRACK_FUZZ_OUT (default docs/results/health.md). The seeds stay untouched: each
# run grows a copy in a temporary folder. A crash leaves its input under
# $PRIORTRACK_FUZZ_BUILD/crashes/<target>/ and makes the script exit non-zero; every crash found
# becomes a regression test. Installs Debian's clang and libclang-rt-14-dev (libFuzzer) if missing.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-1000000}"
build="${PRIORTRACK_FUZZ_BUILD:-build-fuzz}"
out="${PRIORTRACK_FUZZ_OUT:-docs/results/health.md}"
targets=(${PRIORTRACK_FUZZ_TARGETS:-fuzz_observations fuzz_camera fuzz_model_file fuzz_bvh fuzz_asf_amc})
bash scripts/setup.sh
missing=()
for p in clang libclang-rt-14-dev; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "fuzz: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPRIORTRACK_BUILD_FUZZERS=ON \
  -DBUILD_TESTING=OFF -DBUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}"

seeds() {  # seed folders of a target
  case "$1" in
    fuzz_observations) echo fuzz/corpus/observations ;;
    fuzz_camera) echo fuzz/corpus/camera ;;
    fuzz_model_file) echo fuzz/corpus/model_file ;;
    fuzz_bvh) echo tests/fixtures/bvh ;;
    fuzz_asf_amc) echo tests/fixtures/asf tests/fixtures/amc ;;
  esac
}
dict() {
  case "$1" in
    fuzz_observations | fuzz_camera) echo fuzz/json.dict ;;
    fuzz_model_file) echo fuzz/model_file.dict ;;
    fuzz_bvh) echo fuzz/bvh.dict ;;
    fuzz_asf_amc) echo fuzz/asf_amc.dict ;;
  esac
}
max_len() { [[ "$1" == fuzz_model_file ]] && echo 32768 || echo 8192; }

work=$(mktemp -d -t priortrack_fuzz.XXXXXX)
trap 'rm -rf "$work"' EXIT
rows=()
status=0
for t in "${targets[@]}"; do
  mkdir -p "$work/$t" "$build/crashes/$t"
  log="$work/$t.log"
  start=$(date +%s)
  rc=0
  "$build/fuzz/$t" -runs="$runs" -seed=1 -max_len="$(max_len "$t")" -dict="$(dict "$t")" -print_final_stats=1 \
    -artifact_prefix="$build/crashes/$t/" "$work/$t" $(seeds "$t") >"$log" 2>&1 || rc=$?
  seconds=$(($(date +%s) - start))
  executed=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  crashes=$(find "$build/crashes/$t" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
  corpus=$(find "$work/$t" -type f | wc -l)
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | cut -d' ' -f2)
  echo "fuzz: $t: ${executed:-0} executions in ${seconds} s, ${crashes} crash(es), exit ${rc}, coverage ${cov:-?} edges, corpus ${corpus}"
  if ((rc != 0 || crashes > 0)); then status=1; tail -40 "$log" >&2; fi
  rows+=("| \`$t\` | $(seeds "$t" | tr ' ' ',') | ${executed:-0} | ${crashes} | ${cov:-?} | ${corpus} | ${seconds} |")
done

# One level up: every kind of input file mutated and read by the command that reads it
# (scripts/fuzz_cli.py), with the CLI of the main build.
cli_build="${PRIORTRACK_CLI_BUILD:-build}"
cli_runs="${PRIORTRACK_FUZZ_CLI_RUNS:-650}"
[[ -x "$cli_build/priortrack" ]] || { cmake -S . -B "$cli_build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null;
                                      cmake --build "$cli_build" -j"$(nproc)" --target priortrack; }
source scripts/data_root.sh
cli_rc=0
python3 scripts/fuzz_cli.py --build "$cli_build" --runs "$cli_runs" --seed 1 --markdown "$work/cli.md" \
  --keep "$build/crashes/cli" || cli_rc=$?
if ((cli_rc != 0)); then status=1; fi

machine="$(nproc) cores, $(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1), $(clang++ --version | head -1)"
{
  echo "# Code health: fuzzing"
  echo
  echo "Produced by \`bash scripts/fuzz.sh ${runs}\` on $(date -u +%Y-%m-%d) ($machine)."
  echo "Each libFuzzer target (fuzz/) runs ${runs} executions from its checked-in seeds (fixed"
  echo "\`-seed=1\`) under AddressSanitizer and UndefinedBehaviorSanitizer; a crash is any sanitizer"
  echo "report, abort or exception other than \`priortrack::Error\` escaping the reader."
  echo
  echo "| target | seeds | executions | crashes | coverage (edges) | corpus after | seconds |"
  echo "|---|---|---:|---:|---:|---:|---:|"
  printf '%s\n' "${rows[@]}"
  cat <<'FINDINGS'

Findings (each input is kept in fuzz/regressions/):
- `fuzz_observations`: heap-buffer-overflow in `parse_observations` (src/track/observations.cpp),
  a "clean" frame with fewer entries than joints was indexed past its end. Fixed; regression test
  `JsonText.ShortCleanRowsAreRejectedNotReadPastTheirEnd` (tests/cli/test_json_errors.cpp).
- `fuzz_model_file`: a model file whose payload field is a CBOR text string with invalid UTF-8
  and a valid checksum made `PayloadReader::matrix` (src/gp/payload.cpp) throw nlohmann's
  type_error.316 while printing the value into its error message. Fixed (the value is printed
  with invalid bytes replaced); the input is kept in fuzz/regressions/.
- CLI (scripts/fuzz_cli.py): a number beyond double (1e999) in an OpenPose keypoint file, a
  track-many manifest or a clicks file escaped as "unexpected error:
  [json.exception.out_of_range.406]" naming no file. Fixed (core/json_text.h json_parse_error);
  regression test `JsonText.OpenPoseFilesAndManifestsReportAnOverflowWithTheFileAndLine`.
FINDINGS
  echo
  echo "## The command line (scripts/fuzz_cli.py)"
  echo
  echo "\`python3 scripts/fuzz_cli.py --runs ${cli_runs} --seed 1\`: each kind of input file, made valid"
  echo "from the bundled data, mutated (truncated; a line deleted, duplicated or swapped; numbers"
  echo "replaced by nan, inf, 1e999, text or brackets; bytes flipped) and read by the command that"
  echo "reads it. A failure is an exit code other than 0, 1 or 2, a failure without a message, an"
  echo "\"unexpected error\" (an exception that names no file) or a timeout."
  echo
  cat "$work/cli.md"
} >"$out"
echo "fuzz: wrote $out"
exit "$status"
