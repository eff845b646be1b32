#!/usr/bin/env bash
# Pose correction on held-out plants: maps runs with drifting odometry with and without
# `map --correct-poses` and prints the table (Markdown); then a corridor driven out and back.
# Plants: plant2, corridor2 and random plants with evaluation seeds (1000 and up) only.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF
Usage: scripts/evaluate_pose_correction.sh [OUT_DIR] [EXTRA_MAP_ARGS]
Simulates the B21 on plant2, corridor2 and five random evaluation plants (seeds 1000-1004:
smooth, rough, mixed, smooth, rough) with odometry noise a = 0, 0.01 and 0.03 (all four
parameters) and noise seeds 1, 2 and 3; maps each run with the learned model without and with
--correct-poses (the scan matcher), with --correct-poses --correction-lag 20 (the matcher
against a lagged copy of the map), with --correct-poses --particles 50 (the particle
filter) and with --correct-poses --pose-graph (sub-maps and a pose graph); scores the maps and the poses against the truth. Then drives corridor2's long
leg out and back with a = 0.03 and measures where each pass puts the same wall points.
Prints the tables (Markdown) on stdout and writes OUT_DIR/pose_correction.md.
  OUT_DIR         where the runs go (default: out/pose_correction); runs already there are reused
  EXTRA_MAP_ARGS  more options for the corrected maps, in one argument (e.g. "--correction-window 10")
Environment: SEEDS (default "1000 1001 1002 1003 1004": evaluation seeds, 1000 and up only).
Takes about 10 minutes on 2 cores.
EOF
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "evaluate_pose_correction.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "evaluate_pose_correction.sh: at most two arguments" >&2; usage >&2; exit 2; }
OUT="${1:-$ROOT/out/pose_correction}"
EXTRA="${2:-}"
SEEDS="${SEEDS:-1000 1001 1002 1003 1004}"
for s in $SEEDS; do
  [[ "$s" =~ ^[0-9]+$ ]] && [ "$s" -ge 1000 ] || { echo "evaluate_pose_correction.sh: SEEDS: '$s' is not an evaluation seed (1000 and up)" >&2; exit 2; }
done
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$OUT"
SURFACES=(smooth rough mixed smooth rough)
PLANTS="plant2 corridor2"
i=0
for s in $SEEDS; do
  surface=${SURFACES[$((i % 5))]}; i=$((i + 1))
  [ -f "$OUT/random-$s/plant/plant.yaml" ] || "$SONAR_NN" plant --random "$s" --surface "$surface" --out "$OUT/random-$s/plant" > /dev/null
  PLANTS="$PLANTS random-$s"
done
for p in plant2 corridor2; do
  [ -f "$OUT/$p/plant/plant.yaml" ] || "$SONAR_NN" plant --preset "$p" --out "$OUT/$p/plant" > /dev/null
done

map_and_score() {  # run dir, map dir, truth dir, then map options
  local run="$1" map="$2" truth="$3"; shift 3
  "$SONAR_NN" map --rawlog "$run/run.rawlog" --out "$map" "$@" > /dev/null
  "$SONAR_NN" eval --map "$map/map.yaml" --truth "$truth/truth.yaml" --trajectory "$run/truth_path.txt" \
    --estimated-trajectory "$map/trajectory.txt" > "$map/score.json" 2> /dev/null
}

for p in $PLANTS; do
  for a in 0 0.01 0.03; do
    for seed in 1 2 3; do
      dir="$OUT/$p/a$a-s$seed"
      [ -f "$dir/run/run.rawlog" ] || "$SONAR_NN" simulate --plant "$OUT/$p/plant/plant.yaml" --seed "$seed" \
        --odometry-noise "$a,$a,$a,$a" --out "$dir/run" > /dev/null
      map_and_score "$dir/run" "$dir/raw" "$OUT/$p/plant"
      # shellcheck disable=SC2086
      map_and_score "$dir/run" "$dir/corrected" "$OUT/$p/plant" --correct-poses $EXTRA
      map_and_score "$dir/run" "$dir/lagged" "$OUT/$p/plant" --correct-poses --correction-lag 20
      map_and_score "$dir/run" "$dir/filtered" "$OUT/$p/plant" --correct-poses --particles 50
      map_and_score "$dir/run" "$dir/graph" "$OUT/$p/plant" --correct-poses --pose-graph
    done
  done
  echo "evaluate_pose_correction: $p done" >&2
done

# corridor2's long leg (both walls from x = 0 to 6.4 m), out and back.
C="$OUT/corridor-out-and-back"
mkdir -p "$C"
printf '0.7 0.8 0\n7.2 0.8\n0.7 0.8\n' > "$C/waypoints.txt"
[ -f "$C/run/run.rawlog" ] || "$SONAR_NN" simulate --plant "$OUT/corridor2/plant/plant.yaml" --trajectory "$C/waypoints.txt" \
  --seed 1 --odometry-noise 0.03,0.03,0.03,0.03 --out "$C/run" > /dev/null
map_and_score "$C/run" "$C/raw" "$OUT/corridor2/plant"
# shellcheck disable=SC2086
map_and_score "$C/run" "$C/corrected" "$OUT/corridor2/plant" --correct-poses $EXTRA
map_and_score "$C/run" "$C/lagged" "$OUT/corridor2/plant" --correct-poses --correction-lag 20
map_and_score "$C/run" "$C/filtered" "$OUT/corridor2/plant" --correct-poses --particles 50
map_and_score "$C/run" "$C/graph" "$OUT/corridor2/plant" --correct-poses --pose-graph

/usr/bin/python3 - "$OUT" "$PLANTS" "$ROOT/scripts" <<'PY' | tee "$OUT/pose_correction.md"
import json, statistics, sys
out, plants = sys.argv[1], sys.argv[2].split()
sys.path.insert(0, sys.argv[3])
import out_and_back
def score(p, a, s, kind):
    return json.load(open("%s/%s/a%s-s%d/%s/score.json" % (out, p, a, s, kind)))
KINDS = ("raw", "corrected", "lagged", "filtered", "graph")
print("| plant | a | BA noise-free | BA raw | BA matched | BA lagged | BA filtered | BA graph | RMS position raw, matched, lagged, filtered, graph (m) | RMS heading raw, matched, lagged, filtered, graph (deg) |")
print("|---|---|---|---|---|---|---|---|---|---|")
totals = {}
FORMAT = "| %s | %s | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f, %.3f, %.3f, %.3f, %.3f | %.2f, %.2f, %.2f, %.2f, %.2f |"
m = lambda rows, k: statistics.mean(x[k] for x in rows)
for p in plants:
    free = statistics.mean(score(p, "0", s, "raw")["balanced_accuracy"] for s in (1, 2, 3))
    for a in ("0", "0.01", "0.03"):
        runs = {kind: [score(p, a, s, kind) for s in (1, 2, 3)] for kind in KINDS}
        row = ((free,) + tuple(m(runs[k], "balanced_accuracy") for k in KINDS) +
               tuple(m(runs[k], "rms_position_error_m") for k in KINDS) + tuple(m(runs[k], "rms_heading_error_deg") for k in KINDS))
        totals.setdefault(a, []).append(row)
        print(FORMAT % ((p, a) + row))
for a, rows in totals.items():
    mean = [statistics.mean(r[k] for r in rows) for k in range(len(rows[0]))]
    print(FORMAT % (("**mean**", a) + tuple(mean)))

# Out and back: each pass (before / after the turn at the far end) places the corridor's wall
# points y = 0 and y = 1.6 beside the robot; how far apart the two passes put the same point.
def offsets(kind):
    c = out + "/corridor-out-and-back"
    return out_and_back.wall_gap(c + "/run/truth_path.txt", "%s/%s/trajectory.txt" % (c, kind),
                                 [1.0 + 0.25 * k for k in range(21)], (0.0, 1.6))  # 1 m to 6 m along the leg
print()
print("| corridor2 out and back, a = 0.03 | mean gap between the passes' walls (m) | largest (m) | RMS position error (m) |")
print("|---|---|---|---|")
for kind, name in (("raw", "odometry"), ("corrected", "matched (--correct-poses)"), ("lagged", "lagged (--correction-lag 20)"),
                   ("filtered", "filtered (--particles 50)"), ("graph", "pose graph (--pose-graph)")):
    mean_gap, worst = offsets(kind)
    rms = json.load(open("%s/corridor-out-and-back/%s/score.json" % (out, kind)))["rms_position_error_m"]
    print("| %s | %.3f | %.3f | %.3f |" % (name, mean_gap, worst, rms))
PY
