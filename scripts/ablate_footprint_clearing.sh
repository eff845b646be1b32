#!/usr/bin/env bash
# Footprint clearing on validation plants (random seeds 500-506; never an evaluation seed): the
# learned map's scores with and without it, both robots, and with noisy odometry; and how many
# of the cells under the robot's body along its path each map calls occupied.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<USAGE
Usage: scripts/ablate_footprint_clearing.sh [WORK_DIR] [OUT_MD]
Simulates validation plants (random seeds 500-506: smooth, rough, mixed, rough, rough, smooth,
mixed) with the B21 and the P3-DX front array, and the B21 again with odometry noise 0.03 (all
four parameters); maps each run with the learned model with footprint clearing off and on
(map --footprint-clearing 0/1; without explaining away, --explain-away 0, as clearing was chosen)
and scores both against the truth. Writes the mean scores per
surface, the doorways passable and the share of the cells within the robot's radius of its
path that the map calls occupied (P >= 0.65), along the path the map was made from (odometry,
the map's frame) and along the true one, as markdown tables to OUT_MD (default:
WORK_DIR/footprint_clearing.md) and stdout. Takes about two minutes.
  WORK_DIR  where the runs go (default: out/footprint_clearing)
USAGE
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "ablate_footprint_clearing.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 2 ] || { echo "ablate_footprint_clearing.sh: at most two arguments" >&2; usage >&2; exit 2; }
WORK="${1:-$ROOT/out/footprint_clearing}"
OUT="${2:-$WORK/footprint_clearing.md}"
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$WORK"
PLANTS="500:smooth 501:rough 502:mixed 503:rough 504:rough 505:smooth 506:mixed"
for p in $PLANTS; do
  seed=${p%%:*}; surface=${p##*:}
  [ -f "$WORK/plant-$seed/plant.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$WORK/plant-$seed" > /dev/null
done
# Runs: b21, p3dx_front, and b21 with noisy odometry ("b21_noisy").
for arm in b21 p3dx_front b21_noisy; do
  robot=${arm%_noisy}
  noise=()
  [ "$arm" = b21_noisy ] && noise=(--odometry-noise 0.03,0.03,0.03,0.03)
  for p in $PLANTS; do
    seed=${p%%:*}
    run="$WORK/$arm/run-$seed"
    [ -f "$run/run.rawlog" ] || "$SONAR_NN" simulate --plant "$WORK/plant-$seed/plant.yaml" --robot "$ROOT/params/$robot.yaml" \
      "${noise[@]}" --out "$run" > /dev/null
    for clearing in 0 1; do
      out="$WORK/$arm/c$clearing/$seed"
      "$SONAR_NN" map --rawlog "$run/run.rawlog" --robot "$ROOT/params/$robot.yaml" --footprint-clearing "$clearing" \
        --explain-away 0 --out "$out" > /dev/null
      "$SONAR_NN" eval --map "$out/map.yaml" --truth "$WORK/plant-$seed/truth.yaml" --trajectory "$run/truth_path.txt" \
        --plant "$WORK/plant-$seed/plant.yaml" --robot "$ROOT/params/$robot.yaml" > "$out/score.json" 2> /dev/null
    done
  done
  echo "ablate_footprint_clearing: $arm" >&2
done
/usr/bin/python3 - "$WORK" "$PLANTS" <<'PY' | tee "$OUT"
import json, math, statistics, sys
work, plants = sys.argv[1], [p.split(":") for p in sys.argv[2].split()]
keys = ["balanced_accuracy", "false_free_rate", "wall_recall", "wall_precision", "free_recall"]
radius = {"b21": 0.265, "p3dx_front": 0.21}  # the robots' clearing radii (params/*.yaml)

def read_map(d):
    data = open(d + "/map.pgm", "rb").read()
    fields, i = [], 0
    while len(fields) < 4:
        while data[i:i + 1].isspace(): i += 1
        if data[i:i + 1] == b"#":
            while data[i:i + 1] != b"\n": i += 1
            continue
        j = i
        while not data[j:j + 1].isspace(): j += 1
        fields.append(data[i:j]); i = j
    w, h = int(fields[1]), int(fields[2])
    meta = {}
    for line in open(d + "/map.yaml"):
        k, _, v = line.partition(":")
        meta[k.strip()] = v.strip()
    origin = [float(v) for v in meta["origin"].strip("[]").split(",")][:2]
    return w, h, data[i + 1:i + 1 + w * h], float(meta["resolution"]), origin

def occupied_under_path(d, path_file, r):
    # Cells whose centres lie within r of a true pose (poses are a few cm apart), called occupied.
    w, h, px, res, (ox, oy) = read_map(d)
    cells = set()
    for line in open(path_file):
        if line.startswith("#") or not line.strip(): continue
        x, y = map(float, line.split()[1:3])
        cx, cy, n = int((x - ox) / res), int((y - oy) / res), int(r / res) + 1
        for dy in range(-n, n + 1):
            for dx in range(-n, n + 1):
                ix, iy = cx + dx, cy + dy
                if math.hypot(ox + (ix + 0.5) * res - x, oy + (iy + 0.5) * res - y) <= r: cells.add((ix, iy))
    inside = [(x, y) for x, y in cells if 0 <= x < w and 0 <= y < h]
    occ = sum(1 for x, y in inside if (255 - px[(h - 1 - y) * w + x]) / 255.0 >= 0.65)
    return occ, len(inside)

head = "| surface | plants | " + " | ".join(keys) + " | doorways passable | cells under the mapped path occupied | under the true path |"
rule = "|---|---|" + "---|" * len(keys) + "---|---|---|"
titles = {"b21": "B21", "p3dx_front": "P3-DX, front array", "b21_noisy": "B21, odometry noise 0.03 (all four parameters)"}
for arm in ["b21", "p3dx_front", "b21_noisy"]:
    robot = arm.replace("_noisy", "")
    print("%s:\n" % titles[arm])
    print("| footprint clearing " + head)
    print("|---" + rule)
    for clearing in ["0", "1"]:
        for surface in ["smooth", "rough", "mixed"]:
            runs, occ, under, occ_true, under_true = [], 0, 0, 0, 0
            for seed, s in plants:
                if s != surface: continue
                d = "%s/%s/c%s/%s" % (work, arm, clearing, seed)
                runs.append(json.load(open(d + "/score.json")))
                o, n = occupied_under_path(d, d + "/trajectory.txt", radius[robot])
                occ += o; under += n
                o, n = occupied_under_path(d, "%s/%s/run-%s/truth_path.txt" % (work, arm, seed), radius[robot])
                occ_true += o; under_true += n
            doors = sum(len(r.get("doorways") or []) for r in runs)
            passable = sum(sum(1 for x in (r.get("doorways") or []) if x["passable"]) for r in runs)
            print("| %s | %s | %d | %s | %d of %d | %d of %d (%.2f%%) | %d of %d (%.2f%%) |" % (
                  "on" if clearing == "1" else "off", surface, len(runs),
                  " | ".join("%.3f" % statistics.mean(r[k] for r in runs) for k in keys), passable, doors, occ, under,
                  100.0 * occ / max(1, under), occ_true, under_true, 100.0 * occ_true / max(1, under_true)))
    print()
PY
