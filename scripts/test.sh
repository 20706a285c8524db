#!/usr/bin/env bash
# Builds priortrack and runs the whole GoogleTest suite through CTest.
#
# The bundled data (tests/support/required_data.txt, which also lists every file that
# scripts/experiments.json names: `experiments.py check`) are checked first. Under CI (CI=true) or
# with PRIORTRACK_DATA set explicitly, a missing file stops the run here, and a test that would
# skip for missing data fails (tests/support/test_support.h). Otherwise the tests that need the
# missing files skip, and the number of skipped tests is reported at the end.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/data_root.sh
# scripts/experiments.json (the demo's and the results scripts' settings) parses, and every file it
# names is listed in tests/support/required_data.txt, so the check below covers them too.
python3 scripts/experiments.py check
missing=()
while read -r f; do
  [[ -z "$f" || "$f" == \#* ]] && continue
  [[ -e "$PRIORTRACK_DATA/$f" ]] || missing+=("$f")
done < tests/support/required_data.txt
if ((${#missing[@]})); then
  echo "test: the data folder $PRIORTRACK_DATA lacks ${#missing[@]} file(s) the tests need:" >&2
  printf '  %s\n' "${missing[@]}" >&2
  if [[ "$PRIORTRACK_DATA_EXPLICIT" == 1 || ( -n "${CI:-}" && "${CI:-}" != false && "${CI:-}" != 0 ) ]]; then
    echo "test: stopping (CI or an explicit PRIORTRACK_DATA: tests may not skip for missing data)" >&2
    exit 1
  fi
  echo "test: the tests that need them will skip (set PRIORTRACK_DATA to the folder holding cmu/)" >&2
  unset PRIORTRACK_DATA
fi
bash scripts/build.sh
log=$(mktemp -t priortrack_ctest.XXXXXX)
trap 'rm -f "$log"' EXIT
status=0
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 600 2>&1 | tee "$log" || status=$?
skipped=$(grep -c '(Skipped)$' "$log" || true)
echo "test: ${skipped} test(s) skipped"
exit "$status"
