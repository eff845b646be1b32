#!/usr/bin/env bash
# Sets up and builds (scripts/setup.sh), then runs the whole test suite through colcon test.
# Exits non-zero on any failure and prints ctest's summary line.
set -eo pipefail
case "${1:-}" in
  -h|--help)
    cat <<EOF
Usage: scripts/test.sh [--sanitize]
Sets up and builds (scripts/setup.sh), builds and checks the ROS-free core
(scripts/check_core_build.sh; SONAR_NN_SKIP_CORE_BUILD=1 skips it), runs the fuzz harnesses
(all but rawlog) for 10 s each under AddressSanitizer and UndefinedBehaviorSanitizer
(scripts/fuzz.sh; SONAR_NN_SKIP_FUZZ=1 skips it), then runs the whole test suite (GoogleTest unit tests,
rostests, script checks) through colcon test; exits non-zero on any failure. Full output:
log/test_output.txt.
  --sanitize  instead: build the package with AddressSanitizer and UndefinedBehaviorSanitizer
              (any report fails; leaks included) into build-asan/ and install-asan/ and run the
              whole suite on that build. Full output: log/test_sanitize_output.txt. About
              30 minutes on 2 cores (the build 21, the suite 7).
EOF
    exit 0 ;;
  --sanitize) SANITIZE=1 ;;
  ?*) echo "test.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
esac

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
"$ROOT/scripts/setup.sh"

export PATH="/usr/bin:$PATH"
# The whole suite through colcon test on one build (build base, install base, the log file
# under log/, a prefix for the summary line); exits on any failure.
run_suite() {
  local build="$1" install="$2" out="$ROOT/log/$3" label="$4" rc summary
  export CTEST_PARALLEL_LEVEL="${CTEST_PARALLEL_LEVEL:-2}"
  set +e
  colcon test --base-paths "$ROOT" --build-base "$ROOT/$build" --install-base "$ROOT/$install" \
    --event-handlers console_direct+ --return-code-on-test-failure \
    --ctest-args --output-on-failure > "$out" 2>&1
  rc=$?
  set -e
  # ctest's own lines (failures, the summary 'N% tests passed, N tests failed out of N') and
  # any sanitizer report.
  grep -E "^ *[0-9]+/[0-9]+ Test +#|tests passed|tests failed|Failed|\*\*\*|ERROR: (AddressSanitizer|LeakSanitizer)|runtime error:" "$out" || true
  if [ $rc -ne 0 ]; then
    echo "test: FAILED (exit $rc); full output in ${out#"$ROOT"/}" >&2
    grep -E "^\[  FAILED  \]" "$out" | sort -u | head -30 >&2 || true
    exit $rc
  fi
  summary=$(grep -E "tests passed, [0-9]+ tests failed out of [0-9]+" "$out" | tail -n 1)
  if [ -z "$summary" ]; then
    echo "test: no ctest summary found: the suite did not run" >&2
    exit 1
  fi
  echo "test: $label$summary"
}
if [ "${SANITIZE:-0}" = 1 ]; then
  # The same build with the sanitizers compiled in; the suite then runs on it, the rostests'
  # nodes and their sonar_nn calls included (test/ros/helpers.py picks install-asan's programs
  # when its libraries are on the library path).
  flags="-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all"
  echo "test: building with AddressSanitizer and UndefinedBehaviorSanitizer (build-asan/, install-asan/)"
  MAKEFLAGS="${MAKEFLAGS:--j2}" colcon build --base-paths "$ROOT" --build-base "$ROOT/build-asan" --install-base "$ROOT/install-asan" \
    --cmake-args -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS=$flags" \
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=address,undefined" \
    > "$ROOT/log/build_sanitize_output.txt" 2>&1 || { tail -30 "$ROOT/log/build_sanitize_output.txt" >&2; echo "test: FAILED: the sanitized build" >&2; exit 1; }
  # For tests that load the sanitized MRPT plugin into MRPT's own programs (LD_PRELOAD).
  SONAR_NN_SANITIZER_PRELOAD="$(gcc -print-file-name=libasan.so):$(gcc -print-file-name=libubsan.so)"
  export SONAR_NN_SANITIZER_PRELOAD
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:halt_on_error=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  echo "test: running the suite on the sanitized build (colcon test)"
  run_suite build-asan install-asan test_sanitize_output.txt "sanitized: "
  exit 0
fi
# The core without ROS must build and map on its own (skip with SONAR_NN_SKIP_CORE_BUILD=1).
if [ "${SONAR_NN_SKIP_CORE_BUILD:-0}" != 1 ]; then "$ROOT/scripts/check_core_build.sh"; fi
# A short fuzzing run of the parsers and the sonar message conversion, sanitizers on (skip
# with SONAR_NN_SKIP_FUZZ=1). The rawlog and ros_bag harnesses are left to scripts/fuzz.sh: a
# damaged 32-bit length makes MRPT's deserializer (and rosbag's reader) allocate and zero up to
# 4 GiB before it fails, seconds per input.
if [ "${SONAR_NN_SKIP_FUZZ:-0}" != 1 ]; then
  echo "test: fuzzing the parsers and the message conversion for 10 s each (scripts/fuzz.sh 10)"
  SONAR_NN_FUZZ_SEED=1 "$ROOT/scripts/fuzz.sh" 10 plant_yaml robot_yaml model_yaml map_server map_ini sonar_messages || { echo "test: FAILED: a fuzz harness crashed (inputs in build-fuzz/crash-*)" >&2; exit 1; }
fi
echo "test: running the suite (colcon test)"
run_suite build install test_output.txt ""
