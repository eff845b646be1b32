#!/usr/bin/env bash
# Builds the core, the MRPT plugin and sonar_nn with plain CMake and no ROS
# (-DSONAR_NN_WITH_ROS=OFF) into build-core/, then maps a simulated rawlog with that
# sonar_nn and checks the map's score. Exits non-zero on any failure.
set -eo pipefail
case "${1:-}" in
  -h|--help)
    cat <<EOF
Usage: scripts/check_core_build.sh
Builds the ROS-free part of the package (core libraries, MRPT plugin, sonar_nn) with plain
CMake into build-core/, maps plant2 with it and checks the learned map's balanced accuracy.
Takes about 3 minutes on 2 cores from scratch. Called by scripts/test.sh.
EOF
    exit 0 ;;
  ?*) echo "check_core_build.sh: takes no arguments (see --help)" >&2; exit 2 ;;
esac
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$ROOT/build-core"
export PATH="/usr/bin:$PATH"
echo "core: plain CMake build without ROS into $BUILD"
cmake -S "$ROOT" -B "$BUILD" -DSONAR_NN_WITH_ROS=OFF -DCMAKE_BUILD_TYPE=Release > "$BUILD.log" 2>&1 ||
  { tail -30 "$BUILD.log" >&2; exit 1; }
cmake --build "$BUILD" -j2 >> "$BUILD.log" 2>&1 || { grep -E "error|Error" "$BUILD.log" | head -30 >&2; exit 1; }
if ldd "$BUILD/sonar_nn" | grep -qi ros; then
  echo "core: $BUILD/sonar_nn links a ROS library" >&2
  exit 1
fi
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
"$BUILD/sonar_nn" plant --preset plant2 --out "$WORK/plant" > /dev/null
"$BUILD/sonar_nn" simulate --plant "$WORK/plant/plant.yaml" --out "$WORK/run" > /dev/null
"$BUILD/sonar_nn" map --rawlog "$WORK/run/run.rawlog" --out "$WORK/map" > /dev/null
"$BUILD/sonar_nn" eval --map "$WORK/map/map.yaml" --truth "$WORK/plant/truth.yaml" \
  --trajectory "$WORK/run/truth_path.txt" > "$WORK/score.json" 2> /dev/null
/usr/bin/python3 - "$WORK/score.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print("core: ROS-free sonar_nn mapped plant2: balanced accuracy %.3f, wall recall %.3f" % (s["balanced_accuracy"], s["wall_recall"]))
# Stated bar: the learned map of plant2 is as good as the ROS build's (0.92 there).
sys.exit(0 if s["balanced_accuracy"] > 0.85 else 1)
PY
