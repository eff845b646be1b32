#!/usr/bin/env bash
# Maps held-out plants with several sensor models and prints the score table (Markdown).
# Plants: the presets plant2, corridor2 (smooth) and plant3 (rough), and random plants with
# evaluation seeds (from 1000) in smooth and rough versions. Never run on training seeds.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF
Usage: scripts/evaluate_maps.sh [OUT_DIR] [MODELS]
Maps held-out plants (plant2, corridor2, plant3 and random evaluation seeds in smooth and
rough versions) with each sensor model and prints the score table (Markdown) on stdout.
  OUT_DIR  where the plants, runs, maps and score.json files go (default: out/evaluate);
           runs already there are reused
  MODELS   space-separated sensor models, in one argument (default: "mrpt mlp")
Environment: SEEDS (default "1000 1001 1002 1003 1004": evaluation seeds, 1000 and up only).
Takes about 3 minutes for the defaults on 2 cores.
EOF
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "evaluate_maps.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "evaluate_maps.sh: at most two arguments" >&2; usage >&2; exit 2; }
OUT="${1:-$ROOT/out/evaluate}"
MODELS="${2:-mrpt mlp}"
SEEDS="${SEEDS:-1000 1001 1002 1003 1004}"
SONAR_NN="$ROOT/scripts/sonar_nn"
for s in $SEEDS; do
  [[ "$s" =~ ^[0-9]+$ ]] && [ "$s" -ge 1000 ] || { echo "evaluate_maps.sh: SEEDS: '$s' is not an evaluation seed (1000 and up)" >&2; exit 2; }
done
known=$("$SONAR_NN" map --help | sed -n 's/^ *\([a-z0-9-]*\): .*/\1/p')
for m in $MODELS; do
  grep -qx -- "$m" <<< "$known" || { echo "evaluate_maps.sh: unknown model '$m' (known: $(echo $known))" >&2; exit 2; }
done
mkdir -p "$OUT"
echo "evaluate_maps.sh: models $MODELS, seeds $SEEDS; writing under $OUT" >&2

run_plant() {  # name, then the plant arguments
  local name="$1"; shift
  local dir="$OUT/$name"
  if [ ! -f "$dir/run/run.rawlog" ]; then
    "$SONAR_NN" plant "$@" --out "$dir/plant" > /dev/null
    "$SONAR_NN" simulate --plant "$dir/plant/plant.yaml" --robot "$ROOT/params/b21.yaml" --seed 1 --out "$dir/run" > /dev/null
  fi
  for model in $MODELS; do
    "$SONAR_NN" map --rawlog "$dir/run/run.rawlog" --model "$model" --robot "$ROOT/params/b21.yaml" \
      --plant "$dir/plant/plant.yaml" --out "$dir/map_$model" > /dev/null
    "$SONAR_NN" eval --map "$dir/map_$model/map.yaml" --truth "$dir/plant/truth.yaml" \
      --trajectory "$dir/run/truth_path.txt" > "$dir/map_$model/score.json" 2> /dev/null
  done
  echo "evaluate: $name done" >&2
}

run_plant plant2 --preset plant2
run_plant corridor2 --preset corridor2
run_plant plant3 --preset plant3
for seed in $SEEDS; do
  run_plant "random-$seed-smooth" --random "$seed" --surface smooth
  run_plant "random-$seed-rough" --random "$seed" --surface rough
done

/usr/bin/python3 - "$OUT" "$MODELS" <<'PY'
import json, os, sys, statistics
out, models = sys.argv[1], sys.argv[2].split()
keys = ["wall_recall", "wall_precision", "free_recall", "false_free_rate", "balanced_accuracy", "auc", "brier"]
groups = {"smooth": [], "rough": []}
rows = []
for name in sorted(os.listdir(out)):
    if not os.path.isdir(os.path.join(out, name)):
        continue
    surface = "rough" if name.endswith("rough") or name == "plant3" else "smooth"
    groups[surface].append(name)
    for m in models:
        f = os.path.join(out, name, "map_" + m, "score.json")
        if os.path.exists(f):
            rows.append((name, surface, m, json.load(open(f))))
print("| plant | surface | model | " + " | ".join(keys) + " |")
print("|---|---|---|" + "---|" * len(keys))
for name, surface, m, s in rows:
    print("| %s | %s | %s | %s |" % (name, surface, m, " | ".join("%.3f" % s[k] for k in keys)))
print()
print("| surface | model | plants | " + " | ".join("mean " + k for k in keys) + " |")
print("|---|---|---|" + "---|" * len(keys))
for surface in ["smooth", "rough"]:
    for m in models:
        sel = [s for n, su, mm, s in rows if su == surface and mm == m]
        if sel:
            print("| %s | %s | %d | %s |" % (surface, m, len(sel), " | ".join("%.3f" % statistics.mean(x[k] for x in sel) for k in keys)))
PY
