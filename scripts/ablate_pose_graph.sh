#!/usr/bin/env bash
# The pose graph's parts, on validation plants (random seeds 500-535; never an evaluation
# seed), beside the other corrections: drifting B21 runs mapped with raw odometry, the matcher,
# the particle filter and the pose graph with sub-maps of up to 30, 45 (the default) and 60
# rings, without the walls' directions and with sub-maps of fixed length. Then two validation
# corridors (written here, not presets) driven out and back, exact odometry on thirty more
# plants, and drifting runs on all eighteen with two noise seeds.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF2
Usage: scripts/ablate_pose_graph.sh [WORK_DIR] [OUT_MD]
Simulates the B21 on validation plants (random seeds 500-505: smooth, rough, mixed, smooth,
rough, mixed) with odometry noise a = 0, 0.01 and 0.03 on all four parameters (noise seed 1)
and maps each run with the learned model: raw odometry, --correct-poses (the matcher),
--correct-poses --particles 50 (the particle filter) and --correct-poses --pose-graph with
--submap-rings 30, 45 (the default) and 60, and with 45 and the fixed search window
(--submap-window 0), without the consistency check (--no-consistency-check), without the
offsets from the echoes' planes (--no-echo-planes), with the walls' directions from the learned
maps alone and no echo planes (--no-echo-directions), without the walls' directions
(--direction-sigma 0), with sub-maps of fixed length (--min-submap-rings 0)
or without both. Writes the mean balanced accuracy and RMS position
and heading errors per noise level as a markdown table to OUT_MD (default:
WORK_DIR/pose_graph.md) and stdout.
Then drives two validation corridors (9 m x 1.8 m rough with door recesses; 8 m x 2.1 m
smooth with a rough stretch and a column) out and back with a = 0, 0.01 and 0.03 and noise
seeds 1-3, and maps each run with raw odometry and the pose graph: by default, without the
check, with the fixed search window (--submap-window 0), without the echoes' planes, with the
walls' directions from the learned maps alone, without them, and
with the odometry noise fixed at 0.001 and 0.01. The
second table gives the mean gap between the two passes' walls, RMS position error and
balanced accuracy. Then thirty more validation plants (seeds 506-535) with exact odometry:
raw, the pose graph (45- and 30-ring sub-maps), without the consistency check, without the
echoes' planes, with the walls' directions from the learned maps alone, without them, and without them with sub-maps of fixed length (what each costs where there
is nothing to correct; seeds 518-535 were added after the walls' directions were chosen). Last, drifting runs
(a = 0.01 and 0.03, noise seeds 1 and 2) on all eighteen plants: raw, the pose graph, without
the echoes' planes, with the walls' directions from the learned maps alone, without them, with sub-maps of fixed length, and without both; besides the RMS position
error, what is left of it after the turn and shift that best fit the path onto the true one
(the path's own shape error) and that turn. Then the Pioneer 3-DX on the six rooms, both
arrays and the front array alone, raw and the pose graph. About 30 minutes on 2 cores.
  WORK_DIR  where the runs go (default: out/pose_graph); runs already there are reused
EOF2
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "ablate_pose_graph.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "ablate_pose_graph.sh: at most two arguments" >&2; usage >&2; exit 2; }
WORK="${1:-$ROOT/out/pose_graph}"
OUT="${2:-$WORK/pose_graph.md}"
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$WORK"
# map_and_score RUN_DIR TRUTH_YAML OUT_DIR [MAP OPTIONS...]: maps RUN_DIR/run.rawlog into OUT_DIR
# and scores it (OUT_DIR/score.json, written last); an OUT_DIR already scored is kept.
map_and_score() {
  local run=$1 truth=$2 m=$3
  shift 3
  [ -f "$m/score.json" ] && return 0
  "$SONAR_NN" map --rawlog "$run/run.rawlog" "$@" --out "$m" > /dev/null
  "$SONAR_NN" eval --map "$m/map.yaml" --truth "$truth" --trajectory "$run/truth_path.txt" \
    --estimated-trajectory "$m/trajectory.txt" > "$m/score.json.tmp" 2> /dev/null
  mv "$m/score.json.tmp" "$m/score.json"
}
PLANTS="500:smooth 501:rough 502:mixed 503:smooth 504:rough 505:mixed"
NOISE="0 0.01 0.03"
ARMS="raw matched filtered graph30 graph45 graph60 fixed45 unchecked45 noplanes45 noechoes45 nodirections45 constlen45 neither45"
arm_options() {
  case "$1" in
    raw) ;;
    matched) echo "--correct-poses" ;;
    filtered) echo "--correct-poses --particles 50" ;;
    graph*) echo "--correct-poses --pose-graph --submap-rings ${1#graph}" ;;
    fixed*) echo "--correct-poses --pose-graph --submap-rings ${1#fixed} --submap-window 0" ;;
    unchecked*) echo "--correct-poses --pose-graph --submap-rings ${1#unchecked} --no-consistency-check" ;;
    nodirections*) echo "--correct-poses --pose-graph --submap-rings ${1#nodirections} --direction-sigma 0" ;;
    noechoes*) echo "--correct-poses --pose-graph --submap-rings ${1#noechoes} --no-echo-directions" ;;
    noplanes*) echo "--correct-poses --pose-graph --submap-rings ${1#noplanes} --no-echo-planes" ;;
    constlen*) echo "--correct-poses --pose-graph --submap-rings ${1#constlen} --min-submap-rings 0" ;;
    neither*) echo "--correct-poses --pose-graph --submap-rings ${1#neither} --direction-sigma 0 --min-submap-rings 0" ;;
  esac
}
for p in $PLANTS; do
  seed=${p%%:*}; surface=${p##*:}
  [ -f "$WORK/plant-$seed/plant.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$WORK/plant-$seed" > /dev/null
  for a in $NOISE; do
    run="$WORK/$seed/a$a/run"
    [ -f "$run/run.rawlog" ] || "$SONAR_NN" simulate --plant "$WORK/plant-$seed/plant.yaml" --seed 1 \
      --odometry-noise "$a,$a,$a,$a" --out "$run" > /dev/null
    for arm in $ARMS; do
      # shellcheck disable=SC2046
      map_and_score "$run" "$WORK/plant-$seed/truth.yaml" "$WORK/$seed/a$a/$arm" $(arm_options "$arm")
    done
  done
  echo "ablate_pose_graph: plant $seed" >&2
done
/usr/bin/python3 - "$WORK" "$PLANTS" "$NOISE" "$ARMS" <<'PY' | tee "$OUT"
import json, statistics, sys
work, plants, noise, arms = sys.argv[1], [p.split(":")[0] for p in sys.argv[2].split()], sys.argv[3].split(), sys.argv[4].split()
names = {"raw": "raw odometry", "matched": "matched (`--correct-poses`)", "filtered": "filtered (`--particles 50`)",
         "graph30": "pose graph, sub-maps of up to 30 rings", "graph45": "pose graph, up to 45 rings (default)",
         "graph60": "pose graph, up to 60 rings", "fixed45": "pose graph, up to 45 rings, fixed window (`--submap-window 0`)",
         "unchecked45": "pose graph, up to 45 rings, no consistency check (`--no-consistency-check`)",
         "noplanes45": "pose graph, up to 45 rings, no offsets from the echoes' planes (`--no-echo-planes`)",
         "noechoes45": "pose graph, up to 45 rings, the walls' directions from the learned maps alone, no echo planes (`--no-echo-directions`)",
         "nodirections45": "pose graph, up to 45 rings, without the walls' directions (`--direction-sigma 0`)",
         "constlen45": "pose graph, sub-maps of 45 rings always (`--min-submap-rings 0`)",
         "neither45": "pose graph, 45 rings always, without the walls' directions"}
print("| correction | " + " | ".join("a = %s: BA, RMS position (m), RMS heading (deg)" % a for a in noise) + " | mean BA |")
print("|---|" + "---|" * len(noise) + "---|")
for arm in arms:
    cells, bas = [], []
    for a in noise:
        runs = [json.load(open("%s/%s/a%s/%s/score.json" % (work, seed, a, arm))) for seed in plants]
        ba = statistics.mean(r["balanced_accuracy"] for r in runs)
        bas.append(ba)
        cells.append("%.4f, %.3f, %.2f" % (ba, statistics.mean(r["rms_position_error_m"] for r in runs),
                                           statistics.mean(r["rms_heading_error_deg"] for r in runs)))
    print("| %s | %s | %.4f |" % (names[arm], " | ".join(cells), statistics.mean(bas)))
PY

# Validation corridors, out and back.
C="$WORK/corridors"
mkdir -p "$C"
cat > "$C/c1.yaml" <<'EOF2'
name: validation-corridor-1
description: 9 m x 1.8 m corridor, rough walls, a door recess on each side
walls:
  - {from: [0, 0], to: [3, 0], surface: rough}
  - {from: [3, 0], to: [3, -0.4], surface: rough}
  - {from: [3, -0.4], to: [3.9, -0.4], surface: rough}
  - {from: [3.9, -0.4], to: [3.9, 0], surface: rough}
  - {from: [3.9, 0], to: [9, 0], surface: rough}
  - {from: [9, 0], to: [9, 1.8], surface: rough}
  - {from: [9, 1.8], to: [6.5, 1.8], surface: rough}
  - {from: [6.5, 1.8], to: [6.5, 2.2], surface: rough}
  - {from: [6.5, 2.2], to: [5.6, 2.2], surface: rough}
  - {from: [5.6, 2.2], to: [5.6, 1.8], surface: rough}
  - {from: [5.6, 1.8], to: [0, 1.8], surface: rough}
  - {from: [0, 1.8], to: [0, 0], surface: rough}
start: [0.7, 0.9, 0]
EOF2
cat > "$C/c2.yaml" <<'EOF2'
name: validation-corridor-2
description: 8 m x 2.1 m corridor, smooth walls with a rough stretch, a column
walls:
  - {from: [0, 0], to: [5, 0], surface: smooth}
  - {from: [5, 0], to: [8, 0], surface: rough}
  - {from: [8, 0], to: [8, 2.1], surface: smooth}
  - {from: [8, 2.1], to: [3.3, 2.1], surface: smooth}
  - {from: [3.3, 2.1], to: [3.3, 1.75], surface: rough}
  - {from: [3.3, 1.75], to: [3.0, 1.75], surface: rough}
  - {from: [3.0, 1.75], to: [3.0, 2.1], surface: rough}
  - {from: [3.0, 2.1], to: [0, 2.1], surface: smooth}
  - {from: [0, 2.1], to: [0, 0], surface: smooth}
start: [0.7, 1.0, 0]
EOF2
printf '0.7 0.9 0\n8.3 0.9\n0.7 0.9\n' > "$C/c1-waypoints.txt"
printf '0.7 1.0 0\n7.3 1.0\n0.7 1.0\n' > "$C/c2-waypoints.txt"
CORRIDOR_ARMS="raw graph unchecked fixed noplanes noechoes nodirections noise0.001 noise0.01"
corridor_options() {
  case "$1" in
    raw) ;;
    graph) echo "--correct-poses --pose-graph" ;;
    unchecked) echo "--correct-poses --pose-graph --no-consistency-check" ;;
    graph30) echo "--correct-poses --pose-graph --submap-rings 30" ;;
    fixed) echo "--correct-poses --pose-graph --submap-window 0" ;;
    nodirections) echo "--correct-poses --pose-graph --direction-sigma 0" ;;
    noechoes) echo "--correct-poses --pose-graph --no-echo-directions" ;;
    noplanes) echo "--correct-poses --pose-graph --no-echo-planes" ;;
    fixedlength) echo "--correct-poses --pose-graph --min-submap-rings 0" ;;
    neither) echo "--correct-poses --pose-graph --direction-sigma 0 --min-submap-rings 0" ;;
    noise*) n=${1#noise}; echo "--correct-poses --pose-graph --correction-noise $n,$n,$n,$n" ;;
  esac
}
for c in c1 c2; do
  [ -f "$C/$c/plant/plant.yaml" ] || "$SONAR_NN" plant --check "$C/$c.yaml" --out "$C/$c/plant" > /dev/null
  for a in $NOISE; do
    for s in 1 2 3; do
      run="$C/$c/a$a-s$s/run"
      [ -f "$run/run.rawlog" ] || "$SONAR_NN" simulate --plant "$C/$c/plant/plant.yaml" --trajectory "$C/$c-waypoints.txt" \
        --seed "$s" --odometry-noise "$a,$a,$a,$a" --out "$run" > /dev/null
      for arm in $CORRIDOR_ARMS; do
        # shellcheck disable=SC2046
        map_and_score "$run" "$C/$c/plant/truth.yaml" "$C/$c/a$a-s$s/$arm" $(corridor_options "$arm")
      done
    done
  done
  echo "ablate_pose_graph: corridor $c" >&2
done
/usr/bin/python3 - "$C" "$NOISE" "$CORRIDOR_ARMS" "$ROOT/scripts" <<'PY' | tee -a "$OUT"
import json, statistics, sys
work, noise, arms = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
sys.path.insert(0, sys.argv[4])
import out_and_back
# Per corridor: its width and the stretch of it compared (m along the axis).
corridors = {"c1": (1.8, 1.0, 7.5), "c2": (2.1, 1.0, 6.5)}
names = {"raw": "raw odometry", "graph": "pose graph (default)", "unchecked": "pose graph, no consistency check",
         "fixed": "pose graph, fixed window (`--submap-window 0`)",
         "noplanes": "pose graph, no offsets from the echoes' planes (`--no-echo-planes`)",
         "noechoes": "pose graph, the walls' directions from the learned maps alone, no echo planes (`--no-echo-directions`)",
         "nodirections": "pose graph, without the walls' directions (`--direction-sigma 0`)",
         "noise0.001": "pose graph, noise 0.001", "noise0.01": "pose graph, noise 0.01"}
def gap(d, arm, width, x0, x1):
    xs = [x0 + 0.25 * k for k in range(int(round((x1 - x0) / 0.25)) + 1)]
    return out_and_back.wall_gap(d + "/run/truth_path.txt", "%s/%s/trajectory.txt" % (d, arm), xs, (0.0, width))[0]
print()
print("| validation corridors out and back | " + " | ".join("a = %s: wall gap (m), RMS position (m), BA" % a for a in noise) + " | mean BA |")
print("|---|" + "---|" * len(noise) + "---|")
for arm in arms:
    cells, bas = [], []
    for a in noise:
        rows = []
        for c, (width, x0, x1) in corridors.items():
            for s in (1, 2, 3):
                d = "%s/%s/a%s-s%d" % (work, c, a, s)
                j = json.load(open("%s/%s/score.json" % (d, arm)))
                rows.append((gap(d, arm, width, x0, x1), j["rms_position_error_m"],
                             j["balanced_accuracy"]))
        bas.append(statistics.mean(r[2] for r in rows))
        cells.append("%.3f, %.3f, %.4f" % tuple(statistics.mean(r[k] for r in rows) for k in range(3)))
    print("| %s | %s | %.4f |" % (names[arm], " | ".join(cells), statistics.mean(bas)))
PY

# Exact odometry on more validation plants: what the graph costs where there is nothing to correct.
E="$WORK/exact"
EXACT_ARMS="raw graph graph30 unchecked noplanes noechoes nodirections neither"
EXACT_SEEDS="$(seq -s " " 506 535)"
SURFACES=(smooth rough mixed)
for seed in $EXACT_SEEDS; do
  p="$E/plant-$seed"
  [ -f "$p/plant.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "${SURFACES[$((seed % 3))]}" --out "$p" > /dev/null
  run="$E/$seed/run"
  [ -f "$run/run.rawlog" ] || "$SONAR_NN" simulate --plant "$p/plant.yaml" --seed 1 --out "$run" > /dev/null
  for arm in $EXACT_ARMS; do
    # shellcheck disable=SC2046
    map_and_score "$run" "$p/truth.yaml" "$E/$seed/$arm" $(corridor_options "$arm")
  done
done
echo "ablate_pose_graph: exact odometry on seeds 506-535" >&2
/usr/bin/python3 - "$E" "$EXACT_SEEDS" "$EXACT_ARMS" <<'PY' | tee -a "$OUT"
import json, statistics, sys
work, seeds, arms = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
names = {"raw": "raw odometry", "graph": "pose graph (default)", "graph30": "pose graph, 30-ring sub-maps",
         "unchecked": "pose graph, no consistency check", "noplanes": "pose graph, no offsets from the echoes' planes",
         "noechoes": "pose graph, the walls' directions from the learned maps alone, no echo planes",
         "nodirections": "pose graph, without the walls' directions",
         "neither": "pose graph, 45 rings always, without the walls' directions"}
print()
print("| exact odometry, validation seeds 506-535 | mean BA | worst BA change against raw | plants losing more than 0.005 | mean RMS position (m) |")
print("|---|---|---|---|---|")
raw = {s: json.load(open("%s/%s/raw/score.json" % (work, s)))["balanced_accuracy"] for s in seeds}
for arm in arms:
    runs = {s: json.load(open("%s/%s/%s/score.json" % (work, s, arm))) for s in seeds}
    change = [runs[s]["balanced_accuracy"] - raw[s] for s in seeds]
    print("| %s | %.4f | %+.4f | %d | %.3f |" % (names[arm], statistics.mean(r["balanced_accuracy"] for r in runs.values()), min(change),
                                              sum(c < -0.005 for c in change), statistics.mean(r["rms_position_error_m"] for r in runs.values())))
PY

# Drifting runs on all eighteen validation plants, two noise seeds: the walls' directions and
# the sub-maps' length.
D="$WORK/drifting"
DRIFT_ARMS="raw graph noplanes noechoes nodirections fixedlength neither"
DRIFT_NOISE="0.01 0.03"
DRIFT_PLANTS=""
for p in $PLANTS; do DRIFT_PLANTS="$DRIFT_PLANTS ${p%%:*}:$WORK/plant-${p%%:*}"; done
for seed in $(seq 506 517); do DRIFT_PLANTS="$DRIFT_PLANTS $seed:$E/plant-$seed"; done
for entry in $DRIFT_PLANTS; do
  seed=${entry%%:*}; p=${entry#*:}
  for a in $DRIFT_NOISE; do
    for s in 1 2; do
      run="$D/$seed/a$a-s$s/run"
      [ -f "$run/run.rawlog" ] || "$SONAR_NN" simulate --plant "$p/plant.yaml" --seed "$s" --odometry-noise "$a,$a,$a,$a" \
        --out "$run" > /dev/null
      for arm in $DRIFT_ARMS; do
        # shellcheck disable=SC2046
        map_and_score "$run" "$p/truth.yaml" "$D/$seed/a$a-s$s/$arm" $(corridor_options "$arm")
      done
    done
  done
done
echo "ablate_pose_graph: drifting runs on seeds 500-517" >&2
/usr/bin/python3 - "$D" "$DRIFT_PLANTS" "$DRIFT_NOISE" "$DRIFT_ARMS" <<'PY' | tee -a "$OUT"
import json, statistics, sys
work, plants, noise, arms = sys.argv[1], [p.split(":")[0] for p in sys.argv[2].split()], sys.argv[3].split(), sys.argv[4].split()
names = {"raw": "raw odometry", "graph": "pose graph (default)",
         "noplanes": "pose graph, no offsets from the echoes' planes",
         "noechoes": "pose graph, the walls' directions from the learned maps alone, no echo planes",
         "nodirections": "pose graph, without the walls' directions",
         "fixedlength": "pose graph, sub-maps of 45 rings always", "neither": "pose graph, 45 rings always, without the walls' directions"}
print()
print("| drifting, validation seeds 500-517, noise seeds 1-2 | " +
      " | ".join("a = %s: BA, worst BA, RMS position (m), after the best turn and shift (m), size of that turn (deg), RMS heading (deg)" % a
                 for a in noise) + " |")
print("|---|" + "---|" * len(noise))
for arm in arms:
    cells = []
    for a in noise:
        runs = [json.load(open("%s/%s/a%s-s%d/%s/score.json" % (work, seed, a, s, arm))) for seed in plants for s in (1, 2)]
        cells.append("%.4f, %.3f, %.3f, %.3f, %.2f, %.2f" % (
            statistics.mean(r["balanced_accuracy"] for r in runs), min(r["balanced_accuracy"] for r in runs),
            statistics.mean(r["rms_position_error_m"] for r in runs), statistics.mean(r["rms_position_error_aligned_m"] for r in runs),
            statistics.mean(abs(r["alignment_turn_deg"]) for r in runs), statistics.mean(r["rms_heading_error_deg"] for r in runs)))
    print("| %s | %s |" % (names[arm], " | ".join(cells)))
PY

# The Pioneer 3-DX on the six rooms: both arrays (16 sonars, a full ring) and the front array
# alone (8 sonars, the front half), raw odometry and the pose graph (the robot config decides
# the sonars, the network and so the sub-maps; the error figures are the B21's).
P="$WORK/p3dx"
P3_ROBOTS="p3dx p3dx_front"
for robot in $P3_ROBOTS; do
  config="$ROOT/params/$robot.yaml"
  for p in $PLANTS; do
    seed=${p%%:*}
    for a in $NOISE; do
      run="$P/$robot/$seed/a$a/run"
      [ -f "$run/run.rawlog" ] || "$SONAR_NN" simulate --robot "$config" --plant "$WORK/plant-$seed/plant.yaml" --seed 1 \
        --odometry-noise "$a,$a,$a,$a" --out "$run" > /dev/null
      map_and_score "$run" "$WORK/plant-$seed/truth.yaml" "$P/$robot/$seed/a$a/raw" --robot "$config"
      map_and_score "$run" "$WORK/plant-$seed/truth.yaml" "$P/$robot/$seed/a$a/graph" --robot "$config" --correct-poses --pose-graph
    done
  done
  echo "ablate_pose_graph: $robot" >&2
done
/usr/bin/python3 - "$P" "$PLANTS" "$NOISE" "$P3_ROBOTS" <<'PY' | tee -a "$OUT"
import json, statistics, sys
work, plants, noise, robots = sys.argv[1], [p.split(":")[0] for p in sys.argv[2].split()], sys.argv[3].split(), sys.argv[4].split()
print()
print("| Pioneer 3-DX, validation seeds 500-505, noise seed 1 | correction | " +
      " | ".join("a = %s: BA, RMS position (m)" % a for a in noise) + " | a = 0: worst change |")
print("|---|---|" + "---|" * len(noise) + "---|")
for robot in robots:
    for arm in ("raw", "graph"):
        cells = []
        for a in noise:
            runs = [json.load(open("%s/%s/%s/a%s/%s/score.json" % (work, robot, seed, a, arm))) for seed in plants]
            cells.append("%.4f, %.3f" % (statistics.mean(r["balanced_accuracy"] for r in runs), statistics.mean(r["rms_position_error_m"] for r in runs)))
        change = min(json.load(open("%s/%s/%s/a0/%s/score.json" % (work, robot, seed, arm)))["balanced_accuracy"] -
                     json.load(open("%s/%s/%s/a0/raw/score.json" % (work, robot, seed)))["balanced_accuracy"] for seed in plants)
        print("| `%s.yaml` | %s | %s | %+.4f |" % (robot, "pose graph" if arm == "graph" else "raw odometry", " | ".join(cells), change))
PY
