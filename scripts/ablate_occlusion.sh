#!/usr/bin/env bash
# Occlusion on validation plants (random seeds 500-506; never an evaluation seed): the learned
# map's scores per surface for each occlusion threshold, both robots; with noisy odometry; and
# the other local-map models with and without it.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<USAGE
Usage: scripts/ablate_occlusion.sh [WORK_DIR] [OUT_MD]
Maps validation plants (random seeds 500-506: smooth, rough, mixed, rough, rough, smooth,
mixed) with the learned model of the B21 and of the P3-DX front array for occlusion
thresholds 0 (off) to 4 log-odds (compare --occlusion L); then the B21 with odometry noise
0.03 (all four parameters) with occlusion off and at 2, 2.5 (the default) and 3; then the B21's classic
cone and range_sensor_layer models with occlusion off and at the learned model's default. The
learned model is mapped without explaining away (--explain-away 0), as occlusion was chosen. Writes the mean scores per surface as markdown tables to OUT_MD (default:
WORK_DIR/occlusion.md) and stdout. Takes about four minutes.
  WORK_DIR  where the runs go (default: out/occlusion)
USAGE
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "ablate_occlusion.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "ablate_occlusion.sh: at most two arguments" >&2; usage >&2; exit 2; }
WORK="${1:-$ROOT/out/occlusion}"
OUT="${2:-$WORK/occlusion.md}"
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$WORK"
PLANTS="500:smooth 501:rough 502:mixed 503:rough 504:rough 505:smooth 506:mixed"
LEVELS="0 1.5 2 2.5 3 4"
DEFAULT=2.5
NOISY_LEVELS="0 2 $DEFAULT 3"
for p in $PLANTS; do
  seed=${p%%:*}; surface=${p##*:}
  [ -f "$WORK/plant-$seed/plant.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$WORK/plant-$seed" > /dev/null
done
for robot in b21 p3dx_front; do
  for level in $LEVELS; do
    for p in $PLANTS; do
      seed=${p%%:*}
      "$SONAR_NN" compare --plant "$WORK/plant-$seed/plant.yaml" --robot "$ROOT/params/$robot.yaml" --models mlp \
        --occlusion "$level" --explain-away 0 --out "$WORK/$robot/o$level/$seed" > /dev/null
    done
    echo "ablate_occlusion: $robot occlusion $level" >&2
  done
done
# Noisy odometry: the same rawlog for both settings.
for p in $PLANTS; do
  seed=${p%%:*}
  run="$WORK/noisy/run-$seed"
  [ -f "$run/run.rawlog" ] || "$SONAR_NN" simulate --plant "$WORK/plant-$seed/plant.yaml" --odometry-noise 0.03,0.03,0.03,0.03 \
    --out "$run" > /dev/null
  for level in $NOISY_LEVELS; do
    "$SONAR_NN" compare --rawlog "$run/run.rawlog" --truth "$WORK/plant-$seed/truth.yaml" --trajectory "$run/truth_path.txt" \
      --plant "$WORK/plant-$seed/plant.yaml" --models mlp --occlusion "$level" --explain-away 0 --out "$WORK/noisy/o$level/$seed" > /dev/null
  done
done
echo "ablate_occlusion: noisy odometry" >&2
for level in 0 $DEFAULT; do
  for p in $PLANTS; do
    seed=${p%%:*}
    "$SONAR_NN" compare --plant "$WORK/plant-$seed/plant.yaml" --models cone,rsl --occlusion "$level" \
      --out "$WORK/others/o$level/$seed" > /dev/null
  done
done
echo "ablate_occlusion: other models" >&2
/usr/bin/python3 - "$WORK" "$LEVELS" "$PLANTS" "$DEFAULT" "$NOISY_LEVELS" <<'PY' | tee "$OUT"
import json, statistics, sys
work, levels, plants, default = sys.argv[1], sys.argv[2].split(), [p.split(":") for p in sys.argv[3].split()], sys.argv[4]
noisy_levels = sys.argv[5].split()
keys = ["balanced_accuracy", "false_free_rate", "wall_recall", "wall_precision", "free_recall"]
def rows(label, path, model):
    for surface in ["smooth", "rough", "mixed"]:
        runs = [json.load(open("%s/%s/compare.json" % (path, seed)))["models"][model] for seed, s in plants if s == surface]
        doors = sum(r["doorways"] for r in runs)
        passable = sum(round(r["doorways_passable"] * r["doorways"]) for r in runs)
        print("| %s | %s | %d | %s | %d of %d |" % (label, surface, len(runs),
              " | ".join("%.3f" % statistics.mean(r[k] for r in runs) for k in keys), passable, doors))
head = " | surface | plants | " + " | ".join(keys) + " | doorways passable |"
rule = "|---|---|---|" + "---|" * len(keys) + "---|"
print("| robot | occlusion (log-odds)" + head)
print("|---" + rule)
for robot in ["b21", "p3dx_front"]:
    for level in levels:
        rows("%s | %s" % (robot, level if level != "0" else "0 (off)"), "%s/%s/o%s" % (work, robot, level), "mlp")
print()
print("B21, odometry noise 0.03 (all four parameters):")
print()
print("| occlusion (log-odds)" + head)
print(rule)
for level in noisy_levels:
    rows(level if level != "0" else "0 (off)", "%s/noisy/o%s" % (work, level), "mlp")
print()
print("B21, the other local-map models:")
print()
print("| model | occlusion (log-odds)" + head)
print("|---" + rule)
names = {"cone": "classic cone", "rsl": "range_sensor_layer"}
for model in ["cone", "rsl"]:
    for level in ["0", default]:
        rows("%s | %s" % (names[model], level if level != "0" else "0 (off)"), "%s/others/o%s" % (work, level), model)
PY
