#!/usr/bin/env bash
# scripts/test_sanitize.sh — the sanitizer pass of CI (.ci/run, after the README's test command):
# builds priortrack with -DPRIORTRACK_SANITIZE=ON (AddressSanitizer + UndefinedBehaviorSanitizer)
# in build-asan and runs the fast labels under it. Any sanitizer report fails the test.
#
#   bash scripts/test_sanitize.sh [LABEL...]   (default: body motion io track cli; "all": the whole suite)
#
# The data check and the skip policy are scripts/test.sh's (run it first).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/data_root.sh
# Without the data (and without CI or an explicit PRIORTRACK_DATA) the tests that need it skip.
[[ -d "$PRIORTRACK_DATA/cmu" || "$PRIORTRACK_DATA_EXPLICIT" == 1 ]] || unset PRIORTRACK_DATA
labels=("$@")
((${#labels[@]})) || labels=(body motion io track cli)
bash scripts/setup.sh
# -O1: the sanitizers' usual level (-O3 makes the instrumented build about twice as slow to
# compile and finds nothing more); unity builds as in the main build.
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG" -DPRIORTRACK_SANITIZE=ON \
  -DBUILD_BENCHMARKS=OFF >/dev/null
if [[ "${labels[*]}" == all ]]; then
  cmake --build build-asan -j"$(nproc)"
  label_args=()
else
  # Only what the labels run: their test executables (and the CLI the cli tests call).
  targets=()
  for l in "${labels[@]}"; do
    targets+=("test_$l")
    if [[ "$l" == cli ]]; then targets+=(priortrack_cli); fi
  done
  cmake --build build-asan -j"$(nproc)" --target "${targets[@]}"
  label_args=(-L "^($(IFS='|'; echo "${labels[*]}"))\$")
fi
# Leaks are reported too (detect_leaks); a UB report aborts (-fno-sanitize-recover in CMake).
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# OpenCV's gphoto2 back end autodetects USB cameras whenever a video file fails to open (the
# bad-input tests) and leaks in libgphoto2 at exit; priortrack reads files, so it is off here.
export OPENCV_VIDEOIO_PRIORITY_GPHOTO2=0
log=$(mktemp -t priortrack_ctest_asan.XXXXXX)
trap 'rm -f "$log"' EXIT
status=0
ctest --test-dir build-asan "${label_args[@]}" --output-on-failure -j"$(nproc)" --timeout 1200 2>&1 | tee "$log" || status=$?
echo "test_sanitize: $(grep -c '(Skipped)$' "$log" || true) test(s) skipped"
exit "$status"
