#!/usr/bin/env bash
# The pose graph live: mapper_node with ~correct_odometry and ~pose_graph replays drifting
# validation runs at a paced rate, and the poses it publishes as each ring is fused are scored
# against the truth, beside odometry, the matcher and the offline graph.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF
Usage: scripts/evaluate_live_pose_graph.sh [OUT_DIR] [RATE] [GRAPH_INTERVAL]
Simulates the B21 on validation plants (random seeds 500-505: smooth, rough, mixed, smooth,
rough, mixed; never an evaluation seed) with odometry noise a = 0.01 and 0.03 on all four
parameters (noise seed 1), maps each run with sonar_nn map (odometry), map --correct-poses (the
matcher, which works ring by ring as it would live) and map --correct-poses --pose-graph (the
offline graph), then replays it through mapper_node (~correct_odometry, ~pose_graph,
~graph_interval GRAPH_INTERVAL) at RATE times real time on a ROS master of its own and records
the pose the node publishes for each ring as it fuses it. Prints the RMS position error of each
against the truth (Markdown) and writes OUT_DIR/live_pose_graph.md.
  OUT_DIR         where the runs go (default: out/live_pose_graph); runs already there are reused
  RATE            replay speed (default 4; the graph's runs take the same wall time at any rate)
  GRAPH_INTERVAL  rings between two runs of the graph (default 45, the node's)
Takes about 6 minutes on 2 cores at the default rate.
EOF
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "evaluate_live_pose_graph.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 3 ] || { echo "evaluate_live_pose_graph.sh: at most three arguments" >&2; usage >&2; exit 2; }
OUT="${1:-$ROOT/out/live_pose_graph}"
RATE="${2:-4}"
INTERVAL="${3:-45}"
[[ "$RATE" =~ ^[0-9]+([.][0-9]+)?$ ]] && [ "$RATE" != 0 ] || { echo "evaluate_live_pose_graph.sh: RATE '$RATE' must be a number > 0" >&2; exit 2; }
[[ "$INTERVAL" =~ ^[1-9][0-9]*$ ]] || { echo "evaluate_live_pose_graph.sh: GRAPH_INTERVAL '$INTERVAL' must be a whole number >= 1" >&2; exit 2; }
[ -f "$ROOT/install/setup.bash" ] || { echo "evaluate_live_pose_graph.sh: not built yet; run scripts/setup.sh first" >&2; exit 2; }
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$OUT"
RUNS=""
for p in 500:smooth 501:rough 502:mixed 503:smooth 504:rough 505:mixed; do
  seed=${p%%:*}; surface=${p##*:}
  [ -f "$OUT/plant-$seed/truth.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$OUT/plant-$seed" > /dev/null
  for a in 0.01 0.03; do
    d="$OUT/random-$seed-a$a"
    [ -f "$d/run/run.rawlog" ] || "$SONAR_NN" simulate --plant "$OUT/plant-$seed/plant.yaml" --seed 1 \
      --odometry-noise "$a,$a,$a,$a" --out "$d/run" > /dev/null
    [ -f "$d/raw/trajectory.txt" ] || "$SONAR_NN" map --rawlog "$d/run/run.rawlog" --out "$d/raw" > /dev/null
    [ -f "$d/matched/trajectory.txt" ] || "$SONAR_NN" map --rawlog "$d/run/run.rawlog" --correct-poses --out "$d/matched" > /dev/null
    [ -f "$d/graph/trajectory.txt" ] || "$SONAR_NN" map --rawlog "$d/run/run.rawlog" --correct-poses --pose-graph --out "$d/graph" > /dev/null
    RUNS="$RUNS $d"
  done
done

# shellcheck disable=SC1091
source "$ROOT/install/setup.bash"
PORT=$((20000 + $$ % 20000))
export ROS_MASTER_URI="http://localhost:$PORT"
roscore -p "$PORT" > "$OUT/roscore.log" 2>&1 &
CORE=$!
trap 'kill $CORE 2> /dev/null; wait $CORE 2> /dev/null || true' EXIT
NODE="$ROOT/install/sonar_nn_mapping/lib/sonar_nn_mapping/mapper_node"
/usr/bin/python3 - "$NODE" "$SONAR_NN" "$RATE" "$INTERVAL" "$OUT/live_pose_graph.md" $RUNS <<'PY'
import json, math, os, re, statistics, subprocess, sys, time
import rosgraph
import rospy
from geometry_msgs.msg import PoseWithCovarianceStamped
from rosgraph_msgs.msg import Log

node_exe, sonar_nn, rate, interval, out_md, runs = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4]), sys.argv[5], sys.argv[6:]
deadline = time.time() + 30
while not rosgraph.is_master_online():
    if time.time() > deadline:
        sys.exit("evaluate_live_pose_graph: the ROS master did not start (see roscore.log)")
    time.sleep(0.2)
rospy.init_node("live_pose_graph", anonymous=True)


def yaw(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def rings(path):
    return sum(1 for l in open(path) if l.strip() and not l.startswith("#"))


def rms(trajectory, d):
    """sonar_nn eval's RMS position error of a trajectory file ('t x y phi') against the run's truth."""
    truth = os.path.join(os.path.dirname(d), "plant-" + os.path.basename(d).split("-")[1], "truth.yaml")
    done = subprocess.run([sonar_nn, "eval", "--map", d + "/raw/map.yaml", "--truth", truth, "--trajectory",
                           d + "/run/truth_path.txt", "--estimated-trajectory", trajectory],
                          stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, check=True)
    return json.loads(done.stdout)["rms_position_error_m"]


def live(rawlog):
    """The node's poses as published while it replays `rawlog` (stamps: the rings' times)."""
    poses, log = [], []
    subs = [rospy.Subscriber("/live_graph/pose", PoseWithCovarianceStamped,
                             lambda m: poses.append((m.header.stamp.to_sec(), m.pose.pose.position.x, m.pose.pose.position.y,
                                                     yaw(m.pose.pose.orientation)))),
            rospy.Subscriber("/rosout", Log, lambda m: log.append(m.msg) if m.name.endswith("live_graph") else None)]
    time.sleep(1.0)
    node = subprocess.Popen([node_exe, "_rawlog_file:=" + rawlog, "_rate:=%g" % rate, "_publish_replay:=false",
                             "_correct_odometry:=true", "_pose_graph:=true", "_graph_interval:=%d" % interval,
                             "__name:=live_graph"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    end = time.time() + 1200
    while not any("replay done" in l for l in log):
        if time.time() > end or node.poll() is not None:
            node.kill()
            sys.exit("evaluate_live_pose_graph: mapper_node did not finish replaying " + rawlog)
        time.sleep(0.2)
    time.sleep(1.0)
    node.terminate()
    node.wait(30)
    for s in subs:
        s.unregister()
    return poses, sum(1 for l in log if "pose graph over" in l)


table = ["| run | rings (poses heard) | graph runs | odometry | matcher (`map --correct-poses`) | live graph (`mapper_node ~pose_graph`) | offline graph (`map --pose-graph`) |",
         "|---|---|---|---|---|---|---|"]
means = {}
for d in runs:
    name = os.path.basename(d)
    head = open(d + "/raw/trajectory.txt").readline()
    base = float(re.search(r"at ([0-9.]+)\)", head).group(1))
    heard, graph_runs = live(d + "/run/run.rawlog")
    # A ring's pose once, as first published (the node publishes it again after its last run).
    poses = [p for k, p in enumerate(heard) if k == 0 or p[0] > heard[k - 1][0]]
    os.makedirs(d + "/live", exist_ok=True)
    with open(d + "/live/trajectory.txt", "w") as f:  # as sonar_nn map writes one: times from the first observation
        f.write("# t x y phi: the pose mapper_node published for each ring (s from the first observation at %.6f)\n" % base)
        f.writelines("%.6f %.6f %.6f %.6f\n" % (t - base, x, y, p) for t, x, y, p in poses)
    got = {k: rms("%s/%s/trajectory.txt" % (d, k), d) for k in ("raw", "matched", "graph", "live")}
    n = rings(d + "/raw/trajectory.txt")
    # The first few may go before this script's subscription has reached the node.
    if len(poses) < 0.9 * n:
        sys.exit("evaluate_live_pose_graph: %s: only %d poses heard for %d rings" % (name, len(poses), n))
    level = name.rsplit("-a", 1)[1]
    means.setdefault(level, []).append(got)
    table.append("| %s | %d (%d) | %d | %.3f | %.3f | %.3f | %.3f |" % (name, n, len(heard), graph_runs, got["raw"], got["matched"], got["live"], got["graph"]))
    print(table[-1], file=sys.stderr, flush=True)
for level, rs in means.items():
    m = {k: statistics.mean(r[k] for r in rs) for k in rs[0]}
    worse = sum(1 for r in rs if r["live"] > r["raw"])
    table.append("| **mean, a = %s** (live worse than odometry: %d of %d) | | | %.3f | %.3f | %.3f | %.3f |" %
                 (level, worse, len(rs), m["raw"], m["matched"], m["live"], m["graph"]))
text = ("RMS position error (m) of each ring's pose against the truth; live: as mapper_node published it when it fused "
        "the ring (replayed at %g x real time, the graph every %d rings)\n\n" % (rate, interval)) + "\n".join(table) + "\n"
open(out_md, "w").write(text)
print(text)
PY
