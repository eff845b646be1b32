#!/usr/bin/env bash
# Explaining away on validation plants (random seeds 500-529 and six hand-made rooms with
# obstacles near walls; never an evaluation seed or preset): the learned map's scores and
# doorways at several strengths, for the B21 and both P3-DX configurations.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<USAGE
Usage: scripts/ablate_explain_away.sh [WORK_DIR] [OUT_MD]
Maps validation plants with the B21 and the learned model at explaining-away strengths 0 (off),
0.3, 1 and 2 (map --explain-away) and scores each against the truth: random seeds 500-529, each
smooth, rough and mixed, and six rooms written here whose obstacles stand 0.75-1.0 m from a wall
or a corner, with those gaps as their doorways (each smooth and rough); then the P3-DX (the
16-sonar ring and the front array, each with its own network) on random seeds 500-509; then the
B21 with odometry noise a = 0.01 and 0.03 (all four parameters, noise seed 1) on random seeds
500-505, raw odometry, as a robot without pose correction maps. Writes
the mean scores and the doorways passable per group as markdown tables to OUT_MD (default:
WORK_DIR/explain_away.md) and stdout. Takes about fifteen minutes on two cores.
  WORK_DIR  where the runs go (default: out/explain_away)
USAGE
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "ablate_explain_away.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "ablate_explain_away.sh: at most two arguments" >&2; usage >&2; exit 2; }
WORK="${1:-$ROOT/out/explain_away}"
OUT="${2:-$WORK/explain_away.md}"
SONAR_NN="$ROOT/scripts/sonar_nn"
STRENGTHS="0 0.3 1 2"
mkdir -p "$WORK/plants"
# The obstacle rooms (six of scripts/validation_rooms.py), each smooth and rough.
/usr/bin/python3 "$ROOT/scripts/validation_rooms.py" "$WORK/plants"
plants=("$WORK"/plants/room-*.yaml)
for seed in $(seq 500 529); do
  for surface in smooth rough mixed; do
    dir="$WORK/plants/random-$seed-$surface"
    [ -f "$dir/plant.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$dir" > /dev/null
    plants+=("$dir/plant.yaml")
  done
done
for strength in $STRENGTHS; do
  for plant in "${plants[@]}"; do
    name=$(basename "$plant" .yaml)
    [ "$name" = plant ] && name=$(basename "$(dirname "$plant")")
    out="$WORK/s$strength/$name"
    [ -f "$out/compare.json" ] || "$SONAR_NN" compare --plant "$plant" --models mlp --explain-away "$strength" --out "$out" > /dev/null &
    [ "$(jobs -rp | wc -l)" -lt 2 ] || wait -n
  done
  wait
  echo "ablate_explain_away: strength $strength" >&2
done
for robot in p3dx p3dx_front; do
  for strength in $STRENGTHS; do
    for seed in $(seq 500 509); do
      for surface in smooth rough mixed; do
        out="$WORK/$robot/s$strength/random-$seed-$surface"
        [ -f "$out/compare.json" ] || "$SONAR_NN" compare --plant "$WORK/plants/random-$seed-$surface/plant.yaml" --robot "$ROOT/params/$robot.yaml" \
          --models mlp --explain-away "$strength" --out "$out" > /dev/null &
        [ "$(jobs -rp | wc -l)" -lt 2 ] || wait -n
      done
    done
    wait
  done
  echo "ablate_explain_away: $robot" >&2
done
# Drifting odometry: one rawlog per plant and noise level for every strength.
for a in 0.01 0.03; do
  for seed in $(seq 500 505); do
    for surface in smooth rough mixed; do
      plant="$WORK/plants/random-$seed-$surface"
      run="$WORK/noisy/a$a/run-$seed-$surface"
      [ -f "$run/run.rawlog" ] || "$SONAR_NN" simulate --plant "$plant/plant.yaml" --odometry-noise "$a,$a,$a,$a" --out "$run" > /dev/null
      for strength in $STRENGTHS; do
        out="$WORK/noisy/a$a/s$strength/random-$seed-$surface"
        [ -f "$out/compare.json" ] || "$SONAR_NN" compare --rawlog "$run/run.rawlog" --truth "$plant/truth.yaml" --trajectory "$run/truth_path.txt" \
          --plant "$plant/plant.yaml" --models mlp --explain-away "$strength" --out "$out" > /dev/null &
        [ "$(jobs -rp | wc -l)" -lt 2 ] || wait -n
      done
    done
  done
  wait
  echo "ablate_explain_away: odometry noise $a" >&2
done
/usr/bin/python3 - "$WORK" "$STRENGTHS" <<'PY' | tee "$OUT"
import glob, json, statistics, sys
work, strengths = sys.argv[1], sys.argv[2].split()
keys = ["balanced_accuracy", "wall_recall", "wall_precision", "false_free_rate", "free_recall"]
def header(labels):
    print("| " + " | ".join(labels) + " | plants | " + " | ".join(keys) + " | doorways passable |")
    print("|" + "---|" * (len(labels) + 1) + "---|" * len(keys) + "---|")
def row(labels, plants, pattern):  # the mean scores of the runs matching pattern, one table row
    runs = [json.load(open(f))["models"]["mlp"] for f in sorted(glob.glob(pattern))]
    doors = sum(r["doorways"] for r in runs)
    passable = sum(round(r["doorways"] * r["doorways_passable"]) for r in runs if r["doorways"])
    print("| %s | %s, %d | %s | %d of %d |" % (" | ".join(labels), plants, len(runs),
          " | ".join("%.4f" % statistics.mean(r[k] for r in runs) for k in keys), passable, doors))
header(["explain away"])
for group, pattern in [("random, smooth", "random-*-smooth"), ("random, rough", "random-*-rough"), ("random, mixed", "random-*-mixed"),
                       ("obstacle rooms, smooth", "room-*-smooth"), ("obstacle rooms, rough", "room-*-rough")]:
    for s in strengths:
        row([s], group, "%s/s%s/%s/compare.json" % (work, s, pattern))
print()
header(["robot", "explain away"])
for robot in ["p3dx", "p3dx_front"]:
    for surface in ["smooth", "rough", "mixed"]:
        for s in strengths:
            row([robot, s], "random, " + surface, "%s/%s/s%s/random-*-%s/compare.json" % (work, robot, s, surface))
print()
print("The B21 with drifting odometry (raw, not corrected), random seeds 500-505:")
print()
header(["odometry noise a", "explain away"])
for a in ["0.01", "0.03"]:
    for s in strengths:
        row([a, s], "random, all surfaces", "%s/noisy/a%s/s%s/random-*/compare.json" % (work, a, s))
PY
