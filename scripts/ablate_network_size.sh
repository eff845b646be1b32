#!/usr/bin/env bash
# The learned model's size against its map quality, on validation plants (random seeds
# 500-506; never an evaluation seed): one network per hidden-layer shape, trained as the
# shipped B21 model is, then the mean map scores and the per-ring insertion time of each.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF2
Usage: scripts/ablate_network_size.sh [WORK_DIR] [OUT_MD]
Trains the B21 network with hidden layers 32,32 (the seed configuration), 24,24, 20,20,
16,16 and 32 (tanh) and 32,32 (ReLU), all else as the shipped model's provenance says, maps
the validation plants (random seeds 500-506: smooth, rough, mixed, rough, rough, smooth,
mixed) with each (without occlusion or explaining away, --occlusion 0 --explain-away 0, as measured before them), and writes the mean scores, the validation loss and the per-ring
insertion time (one bench run for all) as a markdown table to OUT_MD (default:
WORK_DIR/network_size.md) and stdout. Trained networks are kept in WORK_DIR and reused.
  WORK_DIR  where the networks and runs go (default: out/network_size)
EOF2
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "ablate_network_size.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "ablate_network_size.sh: at most two arguments" >&2; usage >&2; exit 2; }
WORK="${1:-$ROOT/out/network_size}"
OUT="${2:-$WORK/network_size.md}"
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$WORK"
SHAPES="tanh:32,32 tanh:24,24 tanh:20,20 tanh:16,16 tanh:32 relu:32,32"
PLANTS="500:smooth 501:rough 502:mixed 503:rough 504:rough 505:smooth 506:mixed"
for p in $PLANTS; do
  seed=${p%%:*}; surface=${p##*:}
  [ -f "$WORK/plant-$seed/plant.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$WORK/plant-$seed" > /dev/null
done
models=()
for shape in $SHAPES; do
  act=${shape%%:*}; hidden=${shape##*:}; name="${act}_${hidden//,/x}"
  net="$WORK/$name.yaml"
  if [ ! -f "$net" ]; then
    echo "ablate_network_size: training $act $hidden" >&2
    "$SONAR_NN" train --robot "$ROOT/params/b21.yaml" --seed 1 --epochs 40 --hidden "$hidden" --plants 48 --views 40 --near-wall-obstacles 2 \
      --activation "$act" --encoding mirrored --dead-zone 0.15 --out "$net" > "$WORK/$name.train.log"
  fi
  models+=("$net")
  for p in $PLANTS; do
    seed=${p%%:*}
    "$SONAR_NN" compare --plant "$WORK/plant-$seed/plant.yaml" --robot "$ROOT/params/b21.yaml" --models mlp \
      --nn-model "$net" --occlusion 0 --explain-away 0 --out "$WORK/$name/$seed" > /dev/null
  done
  echo "ablate_network_size: mapped with $act $hidden" >&2
done
bench_args=()
for net in "${models[@]}"; do bench_args+=(--nn-model "$net"); done
"$SONAR_NN" bench --insertion-only "${bench_args[@]}" --json "$WORK/bench.json" > "$WORK/bench.log"
/usr/bin/python3 - "$WORK" "$SHAPES" "$PLANTS" <<'PY' | tee "$OUT"
import json, re, statistics, sys
work, shapes, plants = sys.argv[1], sys.argv[2].split(), [p.split(":") for p in sys.argv[3].split()]
bench = json.load(open(work + "/bench.json"))
keys = ["balanced_accuracy", "false_free_rate", "wall_recall", "wall_precision", "free_recall"]
print("| hidden layers | validation loss | " + " | ".join(keys) + " | insertion (ms) | / MRPT stock |")
print("|---|---|" + "---|" * len(keys) + "---|---|")
for shape in shapes:
    act, hidden = shape.split(":")
    name = "%s_%s" % (act, hidden.replace(",", "x"))
    loss = re.search(r"validation_loss: ([0-9.]+)", open("%s/%s.yaml" % (work, name)).read()).group(1)
    runs = [json.load(open("%s/%s/%s/compare.json" % (work, name, seed)))["models"]["mlp"] for seed, _ in plants]
    label = "mlp:" + name
    print("| %s %s | %s | %s | %.4f | %.2f |" % (hidden, act, loss, " | ".join("%.3f" % statistics.mean(r[k] for r in runs) for k in keys),
                                              bench["insertion_ms"][label], bench["insertion_ratio"][label]))
PY
