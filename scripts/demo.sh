#!/usr/bin/env bash
# The main job on the built-in plants: set up, then for plant2 (smooth walls) and plant3
# (rough walls) simulate a B21 run, map it with the shipped learned model and with MRPT's
# stock sonar insertion, score both against the ground truth, and write out/ with the
# maps, one picture per plant (ground truth | MRPT stock | MLP) and a score table.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF
Usage: scripts/demo.sh [OUT_DIR]
Sets up (scripts/setup.sh), then maps plant2 (smooth) and plant3 (rough) with the shipped
learned model and with MRPT's stock sonar insertion, and writes OUT_DIR/plant2.png,
OUT_DIR/plant3.png (truth | MRPT stock | MLP), the maps and OUT_DIR/scores.md.
  OUT_DIR  default: out/
EOF
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "demo.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 1 ] || { echo "demo.sh: at most one argument" >&2; usage >&2; exit 2; }
OUT="${1:-$ROOT/out}"
"$ROOT/scripts/setup.sh"
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$OUT"
start=$(date +%s)

for plant in plant2 plant3; do
  dir="$OUT/$plant"
  echo "demo: $plant"
  "$SONAR_NN" plant --preset "$plant" --out "$dir/plant" > /dev/null
  "$SONAR_NN" simulate --plant "$dir/plant/plant.yaml" --robot "$ROOT/params/b21.yaml" --seed 1 --out "$dir/run" | tail -n 1
  for model in mrpt mlp; do
    "$SONAR_NN" map --rawlog "$dir/run/run.rawlog" --model "$model" --robot "$ROOT/params/b21.yaml" \
      --out "$dir/map_$model" | tail -n 1
    title="$plant: $([ "$model" = mlp ] && echo 'MLP (learned)' || echo 'MRPT stock')"
    "$SONAR_NN" eval --map "$dir/map_$model/map.yaml" --truth "$dir/plant/truth.yaml" \
      --trajectory "$dir/run/truth_path.txt" --picture "$dir/map_$model/eval.png" --title "$title" \
      > "$dir/map_$model/score.json" 2> /dev/null
  done
  "$SONAR_NN" montage --out "$OUT/$plant.png" "$dir/plant/truth.png" "$dir/map_mrpt/eval.png" "$dir/map_mlp/eval.png"
done

# The score table, from the JSON each eval printed.
/usr/bin/python3 - "$OUT" > "$OUT/scores.md" <<'PY'
import json, sys, os
out = sys.argv[1]
keys = ["wall_recall", "wall_precision", "free_recall", "false_free_rate", "balanced_accuracy", "auc", "brier",
        "doorways_passable", "cells_scored"]
def cell(s, k):
    if k == "cells_scored":
        return str(s[k])
    if k == "doorways_passable":  # the share of the plant's named doorways the footprint crosses
        return "-" if s[k] is None else "%d of %d" % (sum(d["passable"] for d in s["doorways"]), len(s["doorways"]))
    return "%.3f" % s[k]
print("| plant | model | " + " | ".join(keys) + " |")
print("|---|---|" + "---|" * len(keys))
for plant in ["plant2", "plant3"]:
    for model in ["mrpt", "mlp"]:
        s = json.load(open(os.path.join(out, plant, "map_" + model, "score.json")))
        cells = [cell(s, k) for k in keys]
        print("| %s | %s | %s |" % (plant, "MRPT stock" if model == "mrpt" else "MLP", " | ".join(cells)))
PY
echo
echo "demo: scores (cells within 1.44 m of the true path; thresholds 0.65 / 0.35; doorways: the B21's footprint"
echo "      crosses the plant's named doorways on cells the map calls free)"
cat "$OUT/scores.md"
echo
echo "demo: pictures $OUT/plant2.png, $OUT/plant3.png; maps in $OUT/<plant>/map_<model>/ ($(( $(date +%s) - start )) s after set-up)"
