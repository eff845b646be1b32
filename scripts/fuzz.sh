#!/usr/bin/env bash
# Builds the libFuzzer harnesses (test/fuzz/) with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer over the whole ROS-free build, and runs each for SECONDS.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF2
Usage: scripts/fuzz.sh [SECONDS] [HARNESS...]
Builds build-fuzz/ (clang, -fsanitize=address,undefined, no ROS) and runs every harness, or
the ones named, for SECONDS each (default 60) from its seed corpus test/fuzz/corpus/NAME
(the package's own valid files), with the dictionary test/fuzz/NAME.dict when there is one.
Prints one line per harness: name, executions, crashes. SONAR_NN_FUZZ_SEED=N fixes
libFuzzer's random seed (the test suite's short run uses 1). New inputs found go to
build-fuzz/corpus/NAME; a crashing input is saved as build-fuzz/crash-NAME-*. Exit status 1
when any harness crashed in this run (inputs saved by earlier runs are not counted again).
Harnesses: plant_yaml robot_yaml model_yaml map_server rawlog map_ini, and with Debian's ROS
libraries sonar_messages (Range, PointCloud and TF as the node converts them) and ros_bag.
EOF2
}
case "${1:-}" in -h|--help) usage; exit 0 ;; esac
SECONDS_EACH="${1:-60}"
[[ "$SECONDS_EACH" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: SECONDS must be a whole number, not '$SECONDS_EACH'" >&2; usage >&2; exit 2; }
shift || true
ALL="plant_yaml robot_yaml model_yaml map_server rawlog map_ini sonar_messages ros_bag"
HARNESSES="${*:-$ALL}"
for h in $HARNESSES; do
  [[ " $ALL " == *" $h "* ]] || { echo "fuzz.sh: unknown harness '$h' (known: $ALL)" >&2; exit 2; }
done
command -v clang++ > /dev/null || { echo "fuzz.sh: clang++ not found (scripts/setup.sh installs clang)" >&2; exit 2; }
BUILD="$ROOT/build-fuzz"
FLAGS="-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined -fsanitize=fuzzer-no-link"
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S "$ROOT" -B "$BUILD" -DSONAR_NN_WITH_ROS=OFF -DSONAR_NN_FUZZ=ON -DCMAKE_BUILD_TYPE=None \
    -DCMAKE_CXX_FLAGS="$FLAGS" -DCMAKE_C_FLAGS="$FLAGS" > "$BUILD.log" 2>&1 || { tail -20 "$BUILD.log" >&2; exit 1; }
fi
targets=()
for h in $HARNESSES; do targets+=("fuzz_$h"); done
echo "fuzz: building ${targets[*]} (clang, ASan + UBSan)" >&2
cmake --build "$BUILD" -j2 --target "${targets[@]}" >> "$BUILD.log" 2>&1 || { grep -E "error" "$BUILD.log" | head -20 >&2; exit 1; }
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
failed=0
printf "%-12s %12s %8s\n" harness executions crashes
for h in $HARNESSES; do
  corpus="$BUILD/corpus/$h"
  mkdir -p "$corpus"
  seed=()
  [ -n "${SONAR_NN_FUZZ_SEED:-}" ] && seed=(-seed="$SONAR_NN_FUZZ_SEED")
  dict=()
  [ -f "$ROOT/test/fuzz/$h.dict" ] && dict=(-dict="$ROOT/test/fuzz/$h.dict")
  log="$BUILD/fuzz_$h.log"
  # A damaged rawlog's string length field (32 bits) makes MRPT's deserializer allocate up to
  # 4 GiB before the read fails with a clear error: allow that much for the rawlog harness;
  limits=(-rss_limit_mb=2048)
  # rosbag reads a record's header and data lengths (32 bits each) the same way.
  case "$h" in rawlog|ros_bag) limits=(-rss_limit_mb=6144 -malloc_limit_mb=4608) ;; esac
  # Findings are counted from this run only: inputs saved by earlier runs (fixed since, or
  # kept for study) are older than this stamp.
  stamp="$BUILD/.fuzz_start_$h"
  touch "$stamp"
  sleep 1  # file times have a resolution of a second on some filesystems
  set +e
  (cd "$BUILD" && ./"fuzz_$h" "$corpus" "$ROOT/test/fuzz/corpus/$h" -max_total_time="$SECONDS_EACH" -timeout=30 \
     "${limits[@]}" -max_len=200000 -print_final_stats=1 -artifact_prefix="$BUILD/crash-$h-" "${seed[@]}" "${dict[@]}" > "$log" 2>&1)
  status=$?
  set -e
  execs=$(grep -oE "stat::number_of_executed_units: [0-9]+" "$log" | grep -oE "[0-9]+$" | tail -1 || true)
  [ -n "$execs" ] || execs=$(grep -oE "^#[0-9]+" "$log" | tail -1 | tr -d '#' || true)
  # libFuzzer's findings: crash-, leak-, timeout- and oom- inputs (a slow-unit- input is only slow).
  crashes=$(find "$BUILD" -maxdepth 1 -newer "$stamp" \( -name "crash-$h-crash-*" -o -name "crash-$h-leak-*" \
    -o -name "crash-$h-timeout-*" -o -name "crash-$h-oom-*" \) | wc -l)
  if [ "$status" -ne 0 ] && [ "$crashes" -eq 0 ]; then crashes=1; fi
  printf "%-12s %12s %8s\n" "$h" "${execs:-0}" "$crashes"
  if [ "$crashes" -ne 0 ]; then
    failed=1
    grep -E "ERROR|SUMMARY|unclear error|runtime error" "$log" | head -5 >&2
  fi
done
exit $failed
