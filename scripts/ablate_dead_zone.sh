#!/usr/bin/env bash
# The output dead zone's ablation on validation plants (random seeds 500-506; never an
# evaluation seed): the learned model's map scores for each dead zone, per robot.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF
Usage: scripts/ablate_dead_zone.sh [WORK_DIR] [OUT_MD]
Maps validation plants (random seeds 500-506: smooth, rough, mixed, rough, rough, smooth,
mixed) with the learned model for output dead zones 0 (the seed paper's) to 0.25, for the B21
and the P3-DX front array, without occlusion or explaining away (--occlusion 0 --explain-away 0: the condition the shipped zone
was chosen in; scripts/ablate_occlusion.sh measures occlusion at that zone), and writes the mean scores as a markdown table to OUT_MD (default:
WORK_DIR/dead_zone.md) and stdout.
  WORK_DIR  where the runs go (default: out/dead_zone)
EOF
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "ablate_dead_zone.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "ablate_dead_zone.sh: at most two arguments" >&2; usage >&2; exit 2; }
WORK="${1:-$ROOT/out/dead_zone}"
OUT="${2:-$WORK/dead_zone.md}"
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$WORK"
PLANTS="500:smooth 501:rough 502:mixed 503:rough 504:rough 505:smooth 506:mixed"
ZONES="0 0.05 0.1 0.15 0.2 0.25"
for p in $PLANTS; do
  seed=${p%%:*}; surface=${p##*:}
  [ -f "$WORK/plant-$seed/plant.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$WORK/plant-$seed" > /dev/null
done
for robot in b21 p3dx_front; do
  for dz in $ZONES; do
    for p in $PLANTS; do
      seed=${p%%:*}
      "$SONAR_NN" compare --plant "$WORK/plant-$seed/plant.yaml" --robot "$ROOT/params/$robot.yaml" --models mlp \
        --dead-zone "$dz" --occlusion 0 --explain-away 0 --out "$WORK/$robot/dz-$dz/$seed" > /dev/null
    done
    echo "ablate_dead_zone: $robot $dz" >&2
  done
done
/usr/bin/python3 - "$WORK" "$ZONES" "$PLANTS" <<'PY' | tee "$OUT"
import json, statistics, sys
work, zones, plants = sys.argv[1], sys.argv[2].split(), [p.split(":") for p in sys.argv[3].split()]
keys = ["balanced_accuracy", "false_free_rate", "wall_recall", "wall_precision", "free_recall"]
print("| robot | dead zone | " + " | ".join(keys) + " | false_free_rate, rough plants |")
print("|---|---|" + "---|" * len(keys) + "---|")
for robot in ["b21", "p3dx_front"]:
    for dz in zones:
        runs = {seed: json.load(open("%s/%s/dz-%s/%s/compare.json" % (work, robot, dz, seed)))["models"]["mlp"] for seed, _ in plants}
        rough = [runs[seed]["false_free_rate"] for seed, surface in plants if surface == "rough"]
        print("| %s | %s | %s | %s |" % (robot, dz, " | ".join("%.3f" % statistics.mean(r[k] for r in runs.values()) for k in keys),
                                        " ".join("%.3f" % x for x in rough)))
PY
