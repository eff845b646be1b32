#!/usr/bin/env bash
# Explaining away on validation plants (random seeds 500-529 and six hand-made rooms with
# obstacles near walls; never an evaluation seed or preset): the learned map's scores and
# doorways at several strengths.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<USAGE
Usage: scripts/ablate_explain_away.sh [WORK_DIR] [OUT_MD]
Maps validation plants with the B21 and the learned model at explaining-away strengths 0 (off),
0.3, 1 and 2 (map --explain-away) and scores each against the truth: random seeds 500-529, each
smooth, rough and mixed, and six rooms written here whose obstacles stand 0.75-1.0 m from a wall
or a corner, with those gaps as their doorways (each smooth and rough). Writes the mean scores
and the doorways passable per group as a markdown table to OUT_MD (default:
WORK_DIR/explain_away.md) and stdout. Takes about ten minutes on two cores.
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
# The obstacle rooms: name, room width and height, start, obstacle (box x0 y0 x1 y1 or
# cylinder cx cy r) and the doorways (name from to).
/usr/bin/python3 - "$WORK/plants" <<'PY'
import sys
out = sys.argv[1]
rooms = {
    "box-near-corner": (5.0, 4.0, (1.0, 2.0), [("box", 3.6, 0.8, 4.2, 1.5)],
                        [("box to south wall", (3.9, 0), (3.9, 0.8)), ("box to east wall", (4.2, 1.15), (5.0, 1.15))]),
    "box-by-north-wall": (7.0, 3.5, (4.0, 1.5), [("box", 1.0, 2.45, 1.8, 2.75)],
                          [("box to north wall", (1.4, 2.75), (1.4, 3.5)), ("box to west wall", (0, 2.6), (1.0, 2.6))]),
    "pillar-near-corner": (5.5, 5.0, (1.5, 1.5), [("cylinder", 4.4, 4.0, 0.25)],
                           [("pillar to north wall", (4.4, 4.25), (4.4, 5.0)), ("pillar to east wall", (4.65, 4.0), (5.5, 4.0))]),
    "two-boxes": (6.0, 4.0, (1.0, 3.0), [("box", 2.0, 1.2, 2.6, 2.0), ("box", 3.5, 1.2, 4.1, 2.0)],
                  [("between the boxes", (2.6, 1.6), (3.5, 1.6)), ("left box to south wall", (2.3, 0), (2.3, 1.2)),
                   ("right box to south wall", (3.8, 0), (3.8, 1.2))]),
    "box-in-corner-pocket": (5.5, 4.0, (3.5, 1.5), [("box", 0.6, 2.6, 1.3, 3.1)], [("box to north wall", (0.95, 3.1), (0.95, 4.0))]),
    "pillar-in-corner-pocket": (4.5, 5.5, (1.5, 3.5), [("cylinder", 3.55, 1.2, 0.3)], [("pillar to south wall", (3.55, 0), (3.55, 0.9))]),
}
for name, (w, h, start, obstacles, doors) in rooms.items():
    for surface in ("smooth", "rough"):
        corners = [(0, 0), (w, 0), (w, h), (0, h)]
        lines = ["name: %s-%s" % (name, surface), 'description: "validation room: obstacles near the walls"', "walls:"]
        lines += ["  - {from: [%g, %g], to: [%g, %g], surface: %s}" % (corners[i] + corners[(i + 1) % 4] + (surface,)) for i in range(4)]
        cylinders = [o for o in obstacles if o[0] == "cylinder"]
        boxes = [o for o in obstacles if o[0] == "box"]
        if cylinders:
            lines.append("cylinders:")
            lines += ["  - {centre: [%g, %g], radius: %g, surface: %s}" % (c[1], c[2], c[3], surface) for c in cylinders]
        if boxes:
            lines.append("polygons:")
            for _, x0, y0, x1, y1 in boxes:
                lines.append("  - {points: [[%g, %g], [%g, %g], [%g, %g], [%g, %g], [%g, %g]], surface: %s}" %
                             (x0, y0, x1, y0, x1, y1, x0, y1, x0, y0, surface))
        lines.append("start: [%g, %g, 0]" % start)
        lines.append("doorways:")
        lines += ["  - {name: %s, from: [%g, %g], to: [%g, %g]}" % (n, a[0], a[1], b[0], b[1]) for n, a, b in doors]
        open("%s/room-%s-%s.yaml" % (out, name, surface), "w").write("\n".join(lines) + "\n")
PY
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
/usr/bin/python3 - "$WORK" "$STRENGTHS" <<'PY' | tee "$OUT"
import glob, json, os, statistics, sys
work, strengths = sys.argv[1], sys.argv[2].split()
keys = ["balanced_accuracy", "wall_recall", "wall_precision", "false_free_rate", "free_recall"]
print("| explain away | plants | " + " | ".join(keys) + " | doorways passable |")
print("|---|---|" + "---|" * len(keys) + "---|")
for group, pattern in [("random, smooth", "random-*-smooth"), ("random, rough", "random-*-rough"), ("random, mixed", "random-*-mixed"),
                       ("obstacle rooms, smooth", "room-*-smooth"), ("obstacle rooms, rough", "room-*-rough")]:
    for s in strengths:
        runs = [json.load(open(f))["models"]["mlp"] for f in sorted(glob.glob("%s/s%s/%s/compare.json" % (work, s, pattern)))]
        doors = sum(r["doorways"] for r in runs)
        passable = sum(round(r["doorways"] * r["doorways_passable"]) for r in runs if r["doorways"])
        print("| %s | %s, %d | %s | %d of %d |" % (s, group, len(runs), " | ".join("%.4f" % statistics.mean(r[k] for r in runs) for k in keys),
                                                  passable, doors))
PY
