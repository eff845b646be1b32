#!/usr/bin/env bash
# The occupied side's dead zone on validation plants (random seeds 500-506; never an
# evaluation seed): the B21's learned map scores per surface for each pair of zones.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<USAGE
Usage: scripts/ablate_occupied_dead_zone.sh [WORK_DIR] [OUT_MD]
Maps validation plants (random seeds 500-506: smooth, rough, mixed, rough, rough, smooth,
mixed) with the B21's learned model for free-side dead zones 0.1 and 0.15 and occupied-side
zones from 0.15 to 0.4 (compare --dead-zone F --dead-zone-occupied O), without occlusion or explaining away
(--occlusion 0 --explain-away 0, as they were measured before them), and writes the mean
scores per surface as a markdown table to OUT_MD (default: WORK_DIR/occupied_dead_zone.md)
and stdout. Takes about two minutes.
  WORK_DIR  where the runs go (default: out/occupied_dead_zone)
USAGE
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "ablate_occupied_dead_zone.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "ablate_occupied_dead_zone.sh: at most two arguments" >&2; usage >&2; exit 2; }
WORK="${1:-$ROOT/out/occupied_dead_zone}"
OUT="${2:-$WORK/occupied_dead_zone.md}"
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$WORK"
PLANTS="500:smooth 501:rough 502:mixed 503:rough 504:rough 505:smooth 506:mixed"
PAIRS="0.15:0.15 0.15:0.25 0.15:0.3 0.15:0.35 0.15:0.4 0.1:0.2 0.1:0.25 0.1:0.3"
for p in $PLANTS; do
  seed=${p%%:*}; surface=${p##*:}
  [ -f "$WORK/plant-$seed/plant.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$WORK/plant-$seed" > /dev/null
done
for pair in $PAIRS; do
  free=${pair%%:*}; occ=${pair##*:}
  for p in $PLANTS; do
    seed=${p%%:*}
    "$SONAR_NN" compare --plant "$WORK/plant-$seed/plant.yaml" --models mlp --dead-zone "$free" --dead-zone-occupied "$occ" --occlusion 0 --explain-away 0 \
      --out "$WORK/f$free-o$occ/$seed" > /dev/null
  done
  echo "ablate_occupied_dead_zone: free $free occupied $occ" >&2
done
/usr/bin/python3 - "$WORK" "$PAIRS" "$PLANTS" <<'PY' | tee "$OUT"
import json, statistics, sys
work, pairs, plants = sys.argv[1], [p.split(":") for p in sys.argv[2].split()], [p.split(":") for p in sys.argv[3].split()]
keys = ["balanced_accuracy", "false_free_rate", "wall_recall", "wall_precision", "free_recall"]
print("| free zone | occupied zone | surface | plants | " + " | ".join(keys) + " | doorways passable |")
print("|---|---|---|---|" + "---|" * len(keys) + "---|")
for free, occ in pairs:
    for surface in ["smooth", "rough", "mixed"]:
        runs = [json.load(open("%s/f%s-o%s/%s/compare.json" % (work, free, occ, seed)))["models"]["mlp"]
                for seed, s in plants if s == surface]
        doors = sum(r["doorways"] for r in runs)
        passable = sum(round(r["doorways_passable"] * r["doorways"]) for r in runs)
        print("| %s | %s | %s | %d | %s | %d of %d |" % (free, occ, surface, len(runs),
              " | ".join("%.3f" % statistics.mean(r[k] for r in runs) for k in keys), passable, doors))
PY
