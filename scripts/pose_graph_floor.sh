#!/usr/bin/env bash
# How far the pose graph is from what its frame allows: drifting validation runs mapped at
# odometry's poses, at the pose graph's, and (map --poses) at the true path itself and at the
# true path moved rigidly into the frame the graph keeps (odometry's pose at its first
# sub-map's anchor, which it holds fixed) or into that of odometry's pose when the robot first
# moves. A graph that got every pose right relative to the others would score as the second;
# odometry's drift before that anchor turns and shifts the whole map, and the sonar alone cannot
# see it (the map frame is the first ring's pose). --held-out measures the same on the held-out
# runs of evaluate_pose_correction.sh, for the acceptance figures only.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF
Usage: scripts/pose_graph_floor.sh [--held-out] [OUT_DIR]
Simulates the B21 on validation plants (random seeds 500-517, never an evaluation seed) with
odometry noise a = 0.01 and 0.03 on all four parameters, noise seeds 1 and 2, and maps each run
six ways: at odometry's poses, with map --correct-poses --pose-graph, and with map --poses at
(1) the true path, (2) the true path in the graph's frame: moved by the rigid motion that takes
the true pose of the graph's first sub-map's anchor ring onto odometry's (the graph holds that
pose fixed), and (3) the true path moved the same way at the first ring where the robot has
moved 2 cm (the end of a first turn in place); and (4) at the graph's poses moved by the turn and
shift that best fit them onto the true path (the graph's map as it would score in a frame that
agreed with the truth's). Prints the mean balanced accuracy and RMS position error of each
(Markdown) and writes OUT_DIR/pose_graph_floor.md.
  --held-out  the runs of scripts/evaluate_pose_correction.sh instead (plant2, corridor2 and
              random evaluation plants 1000-1004, noise seeds 1-3): a measurement only, for the
              acceptance figures; nothing is to be chosen on it
  OUT_DIR     where the runs go (default: out/pose_graph_floor, or out/pose_graph_floor_held_out);
              runs already there are reused
Takes about 6 minutes on 2 cores.
EOF
}
HELD_OUT=""
[ "${1:-}" = "--held-out" ] && { HELD_OUT=1; shift; }
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "pose_graph_floor.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 1 ] || { echo "pose_graph_floor.sh: at most one argument" >&2; usage >&2; exit 2; }
OUT="${1:-$ROOT/out/pose_graph_floor${HELD_OUT:+_held_out}}"
[ -f "$ROOT/install/setup.bash" ] || { echo "pose_graph_floor.sh: not built yet; run scripts/setup.sh first" >&2; exit 2; }
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$OUT"
SURFACES=(smooth rough mixed)
# score MAP_DIR RUN_DIR TRUTH: eval's JSON of the map, with its trajectory's error, to MAP_DIR/score.json.
score() {
  "$SONAR_NN" eval --map "$1/map.yaml" --truth "$3" --trajectory "$2/truth_path.txt" \
    --estimated-trajectory "$1/trajectory.txt" > "$1/score.json.tmp" 2> /dev/null
  mv "$1/score.json.tmp" "$1/score.json"
}
# The true path at the rings' times, moved rigidly so that ring K's true pose lands on its
# odometry pose (K: the graph's first anchor, or the first ring 2 cm from the start).
frames() {
  /usr/bin/python3 - "$@" <<'PY'
import json, math, sys
d = sys.argv[1]
def load(path):
    rows = []
    for line in open(path):
        line = line.split("#")[0].split()
        if line: rows.append([float(v) for v in line[:4]])
    return rows
def wrap(a): return math.atan2(math.sin(a), math.cos(a))
truth, odometry = load(d + "/run/truth_path.txt"), load(d + "/raw/trajectory.txt")
def true_at(t):
    lo, hi = 0, len(truth) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if truth[mid][0] <= t else (lo, mid)
    a, b = truth[lo], truth[hi]
    f = 0.0 if b[0] == a[0] else min(1.0, max(0.0, (t - a[0]) / (b[0] - a[0])))
    return [a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]), a[3] + f * wrap(b[3] - a[3])]
at = [true_at(p[0]) for p in odometry]
anchor = json.load(open(d + "/graph/summary.json"))["pose_graph"]["first_anchor_ring"]
moved = next((k for k, q in enumerate(at) if math.hypot(q[0] - at[0][0], q[1] - at[0][1]) > 0.02), 0)
for name, k in (("graph_frame", anchor), ("moved_frame", moved)):
    o, q = odometry[k][1:4], at[k]
    turn = wrap(o[2] - q[2]); c, s = math.cos(turn), math.sin(turn)
    with open(d + "/" + name + "_poses.txt", "w") as f:
        f.write("# the true path moved so that ring %d's true pose is its odometry pose\n" % k)
        for p, r in zip(odometry, at):
            dx, dy = r[0] - q[0], r[1] - q[1]
            f.write("%.6f %.6f %.6f %.6f\n" % (p[0], o[0] + c * dx - s * dy, o[1] + s * dx + c * dy, wrap(r[2] + turn)))
# The graph's poses moved by the turn and shift that best fit them onto the true path: eval's
# turn (alignment_turn_deg, the least-squares fit over the positions), about the centroids.
graph = load(d + "/graph/trajectory.txt")
gt = [true_at(p[0]) for p in graph]
n = len(graph)
mg = [sum(p[1] for p in graph) / n, sum(p[2] for p in graph) / n]
mt = [sum(q[0] for q in gt) / n, sum(q[1] for q in gt) / n]
turn = math.radians(json.load(open(d + "/graph/score.json"))["alignment_turn_deg"]); c, s = math.cos(turn), math.sin(turn)
with open(d + "/graph_aligned_poses.txt", "w") as f:
    f.write("# the pose graph's poses turned by %.4f deg and shifted onto the true path\n" % math.degrees(turn))
    for p in graph:
        dx, dy = p[1] - mg[0], p[2] - mg[1]
        f.write("%.6f %.6f %.6f %.6f\n" % (p[0], mt[0] + c * dx - s * dy, mt[1] + s * dx + c * dy, wrap(p[3] + turn)))
PY
}

# run PLANT_DIR RUN_DIR NOISE_SEED A: simulates the run and maps it the six ways.
RUNS=""
run() {
  local p=$1 d=$2 s=$3 a=$4
  RUNS="$RUNS $d"
  [ -f "$d/run/run.rawlog" ] || "$SONAR_NN" simulate --plant "$p/plant.yaml" --seed "$s" --odometry-noise "$a,$a,$a,$a" \
    --out "$d/run" > /dev/null
  [ -f "$d/raw/score.json" ] || { "$SONAR_NN" map --rawlog "$d/run/run.rawlog" --out "$d/raw" > /dev/null; score "$d/raw" "$d/run" "$p/truth.yaml"; }
  [ -f "$d/graph/score.json" ] || { "$SONAR_NN" map --rawlog "$d/run/run.rawlog" --correct-poses --pose-graph --out "$d/graph" > /dev/null
                                    score "$d/graph" "$d/run" "$p/truth.yaml"; }
  [ -f "$d/graph_aligned_poses.txt" ] || frames "$d"
  local arm poses
  for arm in truth graph_frame moved_frame graph_aligned; do
    [ -f "$d/$arm/score.json" ] && continue
    poses="$d/${arm}_poses.txt"
    [ "$arm" = truth ] && poses="$d/run/truth_path.txt"
    "$SONAR_NN" map --rawlog "$d/run/run.rawlog" --poses "$poses" --out "$d/$arm" > /dev/null
    score "$d/$arm" "$d/run" "$p/truth.yaml"
  done
}
if [ -n "$HELD_OUT" ]; then
  SET="held-out plant2, corridor2, random 1000-1004, noise seeds 1-3"
  HELD=(plant2:preset corridor2:preset 1000:smooth 1001:rough 1002:mixed 1003:smooth 1004:rough)
  for entry in "${HELD[@]}"; do
    name=${entry%%:*}; kind=${entry##*:}
    p="$OUT/plant-$name"
    if [ "$kind" = preset ]; then
      [ -f "$p/truth.yaml" ] || "$SONAR_NN" plant --preset "$name" --out "$p" > /dev/null
    else
      [ -f "$p/truth.yaml" ] || "$SONAR_NN" plant --random "$name" --surface "$kind" --out "$p" > /dev/null
    fi
    for a in 0.01 0.03; do for s in 1 2 3; do run "$p" "$OUT/$name/a$a-s$s" "$s" "$a"; done; done
    echo "pose_graph_floor: plant $name" >&2
  done
else
  SET="validation seeds 500-517, noise seeds 1-2"
  for seed in $(seq 500 517); do
    case $seed in 500|503) surface=smooth ;; 501|504) surface=rough ;; 502|505) surface=mixed ;; *) surface=${SURFACES[$((seed % 3))]} ;; esac
    p="$OUT/plant-$seed"
    [ -f "$p/truth.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$p" > /dev/null
    for a in 0.01 0.03; do for s in 1 2; do run "$p" "$OUT/$seed/a$a-s$s" "$s" "$a"; done; done
    echo "pose_graph_floor: plant $seed" >&2
  done
fi
# shellcheck disable=SC2086
/usr/bin/python3 - "$SET" $RUNS <<'PY' | tee "$OUT/pose_graph_floor.md"
import json, statistics, sys
label, runs = sys.argv[1], sys.argv[2:]
arms = [("raw", "odometry's poses"), ("graph", "the pose graph (`--correct-poses --pose-graph`)"),
        ("truth", "the true path (`--poses`)"),
        ("graph_frame", "the true path in the graph's frame (odometry's pose at its first anchor)"),
        ("moved_frame", "the true path in the frame of odometry's pose 2 cm from the start"),
        ("graph_aligned", "the pose graph's poses moved by the turn and shift that best fit them onto the true path")]
print("| drifting, " + label + ": mapped at | a = 0.01: BA, worst BA, RMS position (m), whole-path turn (deg) | a = 0.03: BA, worst BA, RMS position (m), whole-path turn (deg) |")
print("|---|---|---|")
for arm, name in arms:
    cells = []
    for a in ("0.01", "0.03"):
        r = [json.load(open("%s/%s/score.json" % (d, arm))) for d in runs if "/a%s-" % a in d]
        ba = [x["balanced_accuracy"] for x in r]
        cells.append("%.4f, %.3f, %.3f, %.2f" % (statistics.mean(ba), min(ba), statistics.mean(x["rms_position_error_m"] for x in r),
                                                statistics.mean(abs(x["alignment_turn_deg"]) for x in r)))
    print("| %s | %s |" % (name, " | ".join(cells)))
PY
