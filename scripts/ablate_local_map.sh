#!/usr/bin/env bash
# The local map's cell size on validation plants (random seeds 500-506; never an evaluation
# seed): the learned network asked at a finer grid of the same 2.88 m square (it takes polar
# coordinates, so any cell centre is a valid query). B21, the shipped model.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF2
Usage: scripts/ablate_local_map.sh [WORK_DIR] [OUT_MD]
Maps validation plants (random seeds 500-506: smooth, rough, mixed, rough, rough, smooth,
mixed) with the learned model on local maps of 12 cm (the seed paper's 24 x 24), 6 cm and
4 cm cells, without occlusion or explaining away (--occlusion 0 --explain-away 0, as measured before them), and writes the mean scores per surface as a markdown table to OUT_MD (default:
WORK_DIR/local_map.md) and stdout.
  WORK_DIR  where the runs go (default: out/local_map)
EOF2
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "ablate_local_map.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "ablate_local_map.sh: at most two arguments" >&2; usage >&2; exit 2; }
WORK="${1:-$ROOT/out/local_map}"
OUT="${2:-$WORK/local_map.md}"
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$WORK"
PLANTS="500:smooth 501:rough 502:mixed 503:rough 504:rough 505:smooth 506:mixed"
CELLS="0.12 0.06 0.04"
for p in $PLANTS; do
  seed=${p%%:*}; surface=${p##*:}
  dir="$WORK/plant-$seed"
  if [ ! -f "$dir/run/run.rawlog" ]; then
    "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$dir/plant" > /dev/null
    "$SONAR_NN" simulate --plant "$dir/plant/plant.yaml" --robot "$ROOT/params/b21.yaml" --seed 1 --out "$dir/run" > /dev/null
  fi
  for cell in $CELLS; do
    "$SONAR_NN" map --rawlog "$dir/run/run.rawlog" --robot "$ROOT/params/b21.yaml" --local-map-cell-size "$cell" \
      --occlusion 0 --explain-away 0 --out "$dir/map-$cell" > /dev/null
    "$SONAR_NN" eval --map "$dir/map-$cell/map.yaml" --truth "$dir/plant/truth.yaml" --trajectory "$dir/run/truth_path.txt" \
      > "$dir/map-$cell/score.json" 2> /dev/null
  done
  echo "ablate_local_map: plant $seed" >&2
done
/usr/bin/python3 - "$WORK" "$CELLS" "$PLANTS" <<'PY' | tee "$OUT"
import json, statistics, sys
work, cells, plants = sys.argv[1], sys.argv[2].split(), [p.split(":") for p in sys.argv[3].split()]
keys = ["balanced_accuracy", "false_free_rate", "wall_recall", "wall_precision", "free_recall"]
print("| local map cell (m) | surface | plants | " + " | ".join(keys) + " | doorways passable |")
print("|---|---|---|" + "---|" * len(keys) + "---|")
for cell in cells:
    for surface in ["smooth", "rough", "mixed"]:
        runs = [json.load(open("%s/plant-%s/map-%s/score.json" % (work, seed, cell))) for seed, s in plants if s == surface]
        doors = [d["passable"] for r in runs for d in r["doorways"]]
        print("| %s | %s | %d | %s | %d of %d |" % (cell, surface, len(runs), " | ".join("%.3f" % statistics.mean(r[k] for r in runs) for k in keys),
                                              sum(doors), len(doors)))
PY
