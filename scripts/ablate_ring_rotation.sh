#!/usr/bin/env bash
# Rings taken while the robot turns, on validation plants (random seeds 500-506; never an
# evaluation seed): a ring's readings are taken bank by bank, and those of the earlier banks
# are re-expressed along each sonar's axis at the ring's pose, so a ring spanning a fast turn
# puts its evidence up to its whole rotation off. Maps each run with rings spanning more than
# the given rotation dropped, for the B21 and the P3-DX, with their shipped learned models.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF2
Usage: scripts/ablate_ring_rotation.sh [WORK_DIR] [OUT_MD]
Simulates the B21 and the P3-DX on validation plants (random seeds 500-506: smooth, rough,
mixed, rough, rough, smooth, mixed; noise-free odometry) and maps each run with the learned
model without occlusion or explaining away (--occlusion 0 --explain-away 0, as measured before them), dropping rings whose readings span more than 20 (the default), 12, 8 or 5 degrees
of robot rotation (map --max-ring-rotation). Writes the mean scores per robot and surface as a
markdown table to OUT_MD (default: WORK_DIR/ring_rotation.md) and stdout. About 5 minutes.
  WORK_DIR  where the runs go (default: out/ring_rotation); runs already there are reused
EOF2
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "ablate_ring_rotation.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "ablate_ring_rotation.sh: at most two arguments" >&2; usage >&2; exit 2; }
WORK="${1:-$ROOT/out/ring_rotation}"
OUT="${2:-$WORK/ring_rotation.md}"
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$WORK"
PLANTS="500:smooth 501:rough 502:mixed 503:rough 504:rough 505:smooth 506:mixed"
ROBOTS="b21 p3dx"
ANGLES="20 12 8 5"
for p in $PLANTS; do
  seed=${p%%:*}; surface=${p##*:}
  [ -f "$WORK/plant-$seed/plant.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$WORK/plant-$seed" > /dev/null
  for robot in $ROBOTS; do
    run="$WORK/$robot/$seed/run"
    [ -f "$run/run.rawlog" ] || "$SONAR_NN" simulate --plant "$WORK/plant-$seed/plant.yaml" --robot "$ROOT/params/$robot.yaml" \
      --seed 1 --out "$run" > /dev/null
    for deg in $ANGLES; do
      m="$WORK/$robot/$seed/map-$deg"
      "$SONAR_NN" map --rawlog "$run/run.rawlog" --robot "$ROOT/params/$robot.yaml" --max-ring-rotation "$deg" --occlusion 0 --explain-away 0 --out "$m" > /dev/null
      "$SONAR_NN" eval --map "$m/map.yaml" --truth "$WORK/plant-$seed/truth.yaml" --robot "$ROOT/params/$robot.yaml" \
        --trajectory "$run/truth_path.txt" > "$m/score.json" 2> /dev/null
    done
  done
  echo "ablate_ring_rotation: plant $seed" >&2
done
/usr/bin/python3 - "$WORK" "$ROBOTS" "$ANGLES" "$PLANTS" <<'PY' | tee "$OUT"
import json, statistics, sys
work, robots, angles, plants = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), [p.split(":") for p in sys.argv[4].split()]
keys = ["balanced_accuracy", "false_free_rate", "wall_recall", "wall_precision", "free_recall"]
print("| robot | max ring rotation (deg) | surface | plants | rings kept | " + " | ".join(keys) + " | doorways passable |")
print("|---|---|---|---|---|" + "---|" * len(keys) + "---|")
for robot in robots:
    for deg in angles:
        for surface in ["smooth", "rough", "mixed"]:
            seeds = [seed for seed, s in plants if s == surface]
            runs = [json.load(open("%s/%s/%s/map-%s/score.json" % (work, robot, seed, deg))) for seed in seeds]
            summaries = [json.load(open("%s/%s/%s/map-%s/summary.json" % (work, robot, seed, deg))) for seed in seeds]
            kept = sum(s["rings"] for s in summaries) / max(1, sum(s["rings"] + s["rings_dropped_for_motion"] for s in summaries))
            doors = [d["passable"] for r in runs for d in r["doorways"]]
            print("| %s | %s | %s | %d | %.2f | %s | %d of %d |" % (
                robot, deg, surface, len(runs), kept, " | ".join("%.3f" % statistics.mean(r[k] for r in runs) for k in keys),
                sum(doors), len(doors)))
PY
