#!/usr/bin/env bash
# The pose graph's sub-map size, on validation plants (random seeds 500-505; never an
# evaluation seed), beside the other corrections: drifting B21 runs mapped with raw odometry,
# the matcher, the particle filter and the pose graph with sub-maps of 30, 45 (the default)
# and 60 rings.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF2
Usage: scripts/ablate_pose_graph.sh [WORK_DIR] [OUT_MD]
Simulates the B21 on validation plants (random seeds 500-505: smooth, rough, mixed, smooth,
rough, mixed) with odometry noise a = 0, 0.01 and 0.03 on all four parameters (noise seed 1)
and maps each run with the learned model: raw odometry, --correct-poses (the matcher),
--correct-poses --particles 50 (the particle filter) and --correct-poses --pose-graph with
--submap-rings 30, 45 (the default) and 60. Writes the mean balanced accuracy and RMS position
and heading errors per noise level as a markdown table to OUT_MD (default:
WORK_DIR/pose_graph.md) and stdout. About 8 minutes on 2 cores.
  WORK_DIR  where the runs go (default: out/pose_graph); runs already there are reused
EOF2
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "ablate_pose_graph.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "ablate_pose_graph.sh: at most two arguments" >&2; usage >&2; exit 2; }
WORK="${1:-$ROOT/out/pose_graph}"
OUT="${2:-$WORK/pose_graph.md}"
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$WORK"
PLANTS="500:smooth 501:rough 502:mixed 503:smooth 504:rough 505:mixed"
NOISE="0 0.01 0.03"
ARMS="raw matched filtered graph30 graph45 graph60"
arm_options() {
  case "$1" in
    raw) ;;
    matched) echo "--correct-poses" ;;
    filtered) echo "--correct-poses --particles 50" ;;
    graph*) echo "--correct-poses --pose-graph --submap-rings ${1#graph}" ;;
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
      m="$WORK/$seed/a$a/$arm"
      [ -f "$m/score.json" ] && continue
      # shellcheck disable=SC2046
      "$SONAR_NN" map --rawlog "$run/run.rawlog" $(arm_options "$arm") --out "$m" > /dev/null
      "$SONAR_NN" eval --map "$m/map.yaml" --truth "$WORK/plant-$seed/truth.yaml" --trajectory "$run/truth_path.txt" \
        --estimated-trajectory "$m/trajectory.txt" > "$m/score.json.tmp" 2> /dev/null
      mv "$m/score.json.tmp" "$m/score.json"
    done
  done
  echo "ablate_pose_graph: plant $seed" >&2
done
/usr/bin/python3 - "$WORK" "$PLANTS" "$NOISE" "$ARMS" <<'PY' | tee "$OUT"
import json, statistics, sys
work, plants, noise, arms = sys.argv[1], [p.split(":")[0] for p in sys.argv[2].split()], sys.argv[3].split(), sys.argv[4].split()
names = {"raw": "raw odometry", "matched": "matched (`--correct-poses`)", "filtered": "filtered (`--particles 50`)",
         "graph30": "pose graph, 30-ring sub-maps", "graph45": "pose graph, 45-ring sub-maps (default)",
         "graph60": "pose graph, 60-ring sub-maps"}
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
