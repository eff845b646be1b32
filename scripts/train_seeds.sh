#!/usr/bin/env bash
# Trains the model with several seeds and both feature encodings, and prints the held-out
# test figures (seeds from 1000) as mean and spread, next to the cone model.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF
Usage: scripts/train_seeds.sh [OUT_DIR] [SEEDS...]
Trains the learned model once per training seed and feature encoding (mirrored, ordered)
and prints the held-out test figures as mean and (min-max), beside the cone model.
  OUT_DIR  where the models and training logs go (default: out/train_seeds); models already
           there are reused
  SEEDS    training seeds, whole numbers (default: 1 2 3)
Takes about 100 s per training on 2 cores (10 minutes for the defaults). Never writes params/.
EOF
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "train_seeds.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
OUT="${1:-$ROOT/out/train_seeds}"
shift || true
SEEDS=("$@")
[ ${#SEEDS[@]} -gt 0 ] || SEEDS=(1 2 3)
for s in "${SEEDS[@]}"; do
  [[ "$s" =~ ^[0-9]+$ ]] || { echo "train_seeds.sh: seed '$s' is not a whole number" >&2; usage >&2; exit 2; }
done
mkdir -p "$OUT"
echo "train_seeds.sh: seeds ${SEEDS[*]}, encodings mirrored and ordered; writing under $OUT" >&2
for enc in mirrored ordered; do
  for seed in "${SEEDS[@]}"; do
    model="$OUT/model_${enc}_seed${seed}.yaml"
    if [ ! -f "$model" ]; then
      echo "train_seeds: encoding $enc, seed $seed"
      "$ROOT/scripts/sonar_nn" train --robot "$ROOT/params/b21.yaml" --seed "$seed" --encoding "$enc" \
        --out "$model" > "$OUT/train_${enc}_seed${seed}.log"
      grep -E "^  (smooth|rough) " "$OUT/train_${enc}_seed${seed}.log" | sed "s/^/  /"
    fi
  done
done

# Table: mean and (min-max) over seeds, per encoding, surface and model.
echo
echo "| encoding | surface | model | accuracy | balanced accuracy | AUC | seeds |"
echo "|---|---|---|---|---|---|---|"
for enc in mirrored ordered; do
  for surface in smooth rough; do
    for model in mlp cone; do
      awk -v key="test_${surface}_${model}_" -v enc="$enc" -v surface="$surface" -v model="$model" '
        index($1, key) == 1 {
          gsub(/"/, "", $2); name = substr($1, length(key) + 1); sub(/:$/, "", name)
          v[name, ++n[name]] = $2
        }
        END {
          printf "| %s | %s | %s |", enc, surface, model
          split("accuracy balanced_accuracy auc", names, " ")
          for (k = 1; k <= 3; ++k) {
            m = names[k]; s = 0; lo = 1e9; hi = -1e9
            for (i = 1; i <= n[m]; ++i) { s += v[m, i]; if (v[m, i] < lo) lo = v[m, i]; if (v[m, i] > hi) hi = v[m, i] }
            printf " %.3f (%.3f-%.3f) |", s / n[m], lo, hi
          }
          printf " %d |\n", n["auc"]
        }' "$OUT"/model_"${enc}"_seed*.yaml
    done
  done
done
