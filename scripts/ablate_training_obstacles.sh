#!/usr/bin/env bash
# Training with obstacles added near the walls (train --near-wall-obstacles) against training
# on the random plants alone, over three training seeds, on validation plants (random seeds
# 500-517 and the rooms of scripts/validation_rooms.py; never an evaluation seed or preset).
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<USAGE
Usage: scripts/ablate_training_obstacles.sh [WORK_DIR] [OUT_MD]
Trains the B21 network with 0 and 2 obstacles added near the walls of each training plant
(train --near-wall-obstacles), seeds 1, 2 and 3, all else as the shipped model's recipe,
maps validation plants with each (without explaining away, --explain-away 0, as the shipped
recipe was chosen; random seeds 500-517, each smooth, rough and mixed, and the
ten rooms of scripts/validation_rooms.py --pockets, each smooth and rough, whose obstacles
leave 0.75-1.05 m passages to the walls) and writes the mean scores and the doorways passable
per group, mean over the seeds and seed by seed, as markdown to OUT_MD (default:
WORK_DIR/training_obstacles.md) and stdout. Trained networks are kept in WORK_DIR and reused.
Takes about 15 minutes on two cores.
  WORK_DIR  where the networks and runs go (default: out/training_obstacles)
USAGE
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "ablate_training_obstacles.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "ablate_training_obstacles.sh: at most two arguments" >&2; usage >&2; exit 2; }
WORK="${1:-$ROOT/out/training_obstacles}"
OUT="${2:-$WORK/training_obstacles.md}"
SONAR_NN="$ROOT/scripts/sonar_nn"
SETTINGS="0 2"
SEEDS="1 2 3"
mkdir -p "$WORK/plants"
/usr/bin/python3 "$ROOT/scripts/validation_rooms.py" "$WORK/plants" --pockets
plants=("$WORK"/plants/room-*.yaml)
for seed in $(seq 500 517); do
  for surface in smooth rough mixed; do
    dir="$WORK/plants/random-$seed-$surface"
    [ -f "$dir/plant.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$dir" > /dev/null
    plants+=("$dir/plant.yaml")
  done
done
for n in $SETTINGS; do
  for s in $SEEDS; do
    net="$WORK/nw${n}_seed$s.yaml"
    [ -f "$net" ] || "$SONAR_NN" train --robot "$ROOT/params/b21.yaml" --seed "$s" --near-wall-obstacles "$n" --test-plants 0 \
      --out "$net" > "$WORK/nw${n}_seed$s.train.log" &
    [ "$(jobs -rp | wc -l)" -lt 2 ] || wait -n
  done
done
wait
echo "ablate_training_obstacles: networks trained" >&2
for n in $SETTINGS; do
  for s in $SEEDS; do
    for plant in "${plants[@]}"; do
      name=$(basename "$plant" .yaml)
      [ "$name" = plant ] && name=$(basename "$(dirname "$plant")")
      out="$WORK/nw${n}_seed$s/$name"
      [ -f "$out/compare.json" ] || "$SONAR_NN" compare --plant "$plant" --models mlp --nn-model "$WORK/nw${n}_seed$s.yaml" \
        --explain-away 0 --out "$out" > /dev/null &
      [ "$(jobs -rp | wc -l)" -lt 2 ] || wait -n
    done
    wait
    echo "ablate_training_obstacles: mapped with $n near-wall obstacles, seed $s" >&2
  done
done
/usr/bin/python3 - "$WORK" "$SETTINGS" "$SEEDS" <<'PY' | tee "$OUT"
import glob, json, statistics, sys
work, settings, seeds = sys.argv[1], sys.argv[2].split(), sys.argv[3].split()
keys = ["balanced_accuracy", "wall_recall", "wall_precision", "false_free_rate", "free_recall"]
groups = [("random, smooth", "random-*-smooth"), ("random, rough", "random-*-rough"), ("random, mixed", "random-*-mixed"),
          ("rooms, smooth", "room-*-smooth"), ("rooms, rough", "room-*-rough")]
def runs(n, s, pattern):
    return [json.load(open(f))["models"]["mlp"] for f in sorted(glob.glob("%s/nw%s_seed%s/%s/compare.json" % (work, n, s, pattern)))]
def doors(rs):
    return sum(round(r["doorways"] * r["doorways_passable"]) for r in rs if r["doorways"]), sum(r["doorways"] for r in rs)
print("Mean over training seeds %s:\n" % ", ".join(seeds))
print("| near-wall obstacles | plants | " + " | ".join(keys) + " | doorways passable (per seed) |")
print("|---|---|" + "---|" * len(keys) + "---|")
for group, pattern in groups:
    for n in settings:
        per_seed = [runs(n, s, pattern) for s in seeds]
        means = [statistics.mean(statistics.mean(r[k] for r in rs) for rs in per_seed) for k in keys]
        d = [doors(rs) for rs in per_seed]
        print("| %s | %s, %d | %s | %s of %d |" % (n, group, len(per_seed[0]), " | ".join("%.4f" % m for m in means),
                                                  ", ".join(str(p) for p, _ in d), d[0][1]))
print("\nBalanced accuracy seed by seed:\n")
print("| near-wall obstacles | seed | " + " | ".join(g for g, _ in groups) + " |")
print("|---|---|" + "---|" * len(groups))
for n in settings:
    for s in seeds:
        print("| %s | %s | %s |" % (n, s, " | ".join("%.4f" % statistics.mean(r["balanced_accuracy"] for r in runs(n, s, p)) for _, p in groups)))
PY
