#!/usr/bin/env bash
# Sets up and builds (scripts/setup.sh), then runs the whole test suite through colcon test.
# Exits non-zero on any failure and prints ctest's summary line.
set -eo pipefail
case "${1:-}" in
  -h|--help)
    cat <<EOF
Usage: scripts/test.sh
Sets up and builds (scripts/setup.sh), builds and checks the ROS-free core
(scripts/check_core_build.sh; SONAR_NN_SKIP_CORE_BUILD=1 skips it), runs every fuzz harness
for 10 s under AddressSanitizer and UndefinedBehaviorSanitizer (scripts/fuzz.sh 10;
SONAR_NN_SKIP_FUZZ=1 skips it), then runs the whole test suite (GoogleTest unit tests,
rostests, script checks) through colcon test; exits non-zero on any failure. Full output:
log/test_output.txt.
EOF
    exit 0 ;;
  ?*) echo "test.sh: takes no arguments (see --help)" >&2; exit 2 ;;
esac

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
"$ROOT/scripts/setup.sh"

export PATH="/usr/bin:$PATH"
# The core without ROS must build and map on its own (skip with SONAR_NN_SKIP_CORE_BUILD=1).
if [ "${SONAR_NN_SKIP_CORE_BUILD:-0}" != 1 ]; then "$ROOT/scripts/check_core_build.sh"; fi
# A short fuzzing run of every parser, sanitizers on (skip with SONAR_NN_SKIP_FUZZ=1).
if [ "${SONAR_NN_SKIP_FUZZ:-0}" != 1 ]; then
  echo "test: fuzzing every parser for 10 s (scripts/fuzz.sh 10)"
  SONAR_NN_FUZZ_SEED=1 "$ROOT/scripts/fuzz.sh" 10 || { echo "test: FAILED: a fuzz harness crashed (inputs in build-fuzz/crash-*)" >&2; exit 1; }
fi
export CTEST_PARALLEL_LEVEL="${CTEST_PARALLEL_LEVEL:-2}"
echo "test: running the suite (colcon test)"
set +e
colcon test --base-paths "$ROOT" --build-base "$ROOT/build" --install-base "$ROOT/install" \
  --event-handlers console_direct+ --return-code-on-test-failure \
  --ctest-args --output-on-failure > "$ROOT/log/test_output.txt" 2>&1
rc=$?
set -e
# ctest's own lines: failures and the summary ('100% tests passed, 0 tests failed out of N').
grep -E "^ *[0-9]+/[0-9]+ Test +#|tests passed|tests failed|Failed|\*\*\*" "$ROOT/log/test_output.txt" || true
if [ $rc -ne 0 ]; then
  echo "test: FAILED (exit $rc); full output in log/test_output.txt" >&2
  grep -E "^\[  FAILED  \]" "$ROOT/log/test_output.txt" | sort -u | head -30 >&2 || true
  exit $rc
fi
summary=$(grep -E "tests passed, [0-9]+ tests failed out of [0-9]+" "$ROOT/log/test_output.txt" | tail -n 1)
if [ -z "$summary" ]; then
  echo "test: no ctest summary found: the suite did not run" >&2
  exit 1
fi
echo "test: $summary"
