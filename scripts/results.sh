#!/usr/bin/env bash
# Regenerates docs/RESULTS.md (and its pictures in docs/img/): every sensor model on the
# presets and on held-out random plants (evaluation seeds from 1000, smooth, rough and
# mixed), scored on the same cells, plus the benchmark figures.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF
Usage: scripts/results.sh [--reuse] [WORK_DIR]
Regenerates docs/RESULTS.md: every sensor model on the presets and on held-out random plants
(evaluation seeds 1000-1004, smooth, rough and mixed), the P3-DX front array, the ROS bag paths
and a one-hour bag, plus the benchmark.
  --reuse   keep the stages whose outputs WORK_DIR already holds (delete one to redo it)
  WORK_DIR  where the runs and maps go (default: out/results)
It REWRITES the tracked docs/RESULTS.md, docs/img/{compare,scan}_*.png and
docs/img/pose_graph_out_and_back.png (git shows the difference). Takes about 4 minutes on 2
cores after set-up.
EOF
}
REUSE=""
[ "${1:-}" = "--reuse" ] && { REUSE=1; shift; }
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "results.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 1 ] || { echo "results.sh: at most one argument" >&2; usage >&2; exit 2; }
WORK="${1:-$ROOT/out/results}"
# With --reuse, a stage whose output is already in WORK is not run again.
have() { [ -n "$REUSE" ] && [ -f "$1" ] && echo "results: reusing $1" >&2; }
echo "results.sh: working in $WORK; will rewrite $ROOT/docs/RESULTS.md and docs/img/" >&2
"$ROOT/scripts/setup.sh"
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$WORK" "$ROOT/docs/img"
SEEDS="1000 1001 1002 1003 1004"

compare_plant() {  # name, plant arguments
  local name="$1"; shift
  have "$WORK/$name/compare/compare.json" && return
  "$SONAR_NN" plant "$@" --out "$WORK/$name/plant" > /dev/null
  "$SONAR_NN" compare --plant "$WORK/$name/plant/plant.yaml" --robot "$ROOT/params/b21.yaml" --seed 1 \
    --out "$WORK/$name/compare" > "$WORK/$name/compare.log"
  echo "results: $name" >&2
}

for preset in plant1 plant2 plant3 corridor1 corridor2; do compare_plant "$preset" --preset "$preset"; done
for seed in $SEEDS; do
  for surface in smooth rough mixed; do compare_plant "random-$seed-$surface" --random "$seed" --surface "$surface"; done
done
for pic in plant2 plant3 corridor1; do cp "$WORK/$pic/compare/compare.png" "$ROOT/docs/img/compare_$pic.png"; done
for pic in plant2 plant3; do
  have "$WORK/$pic/scan/scan.png" || \
  "$SONAR_NN" simulate --scan --plant "$WORK/$pic/plant/plant.yaml" --pose 2.0,1.5,0 --out "$WORK/$pic/scan" > /dev/null
  cp "$WORK/$pic/scan/scan.png" "$ROOT/docs/img/scan_$pic.png"
done

# The Pioneer 3-DX with its front array only, on the plants the issue names.
p3dx_plant() {  # name, plant arguments
  local name="$1"; shift
  have "$WORK/p3dx/$name/compare/compare.json" && return
  "$SONAR_NN" plant "$@" --out "$WORK/p3dx/$name/plant" > /dev/null
  "$SONAR_NN" compare --plant "$WORK/p3dx/$name/plant/plant.yaml" --robot "$ROOT/params/p3dx_front.yaml" --seed 1 \
    --models mlp,mrpt,rsl,cone,oracle --out "$WORK/p3dx/$name/compare" > "$WORK/p3dx/$name/compare.log"
  echo "results: p3dx_front $name" >&2
}
p3dx_plant plant2 --preset plant2
p3dx_plant corridor2 --preset corridor2
p3dx_plant random-1000-smooth --random 1000 --surface smooth
p3dx_plant random-1001-rough --random 1001 --surface rough
p3dx_plant random-1002-mixed --random 1002 --surface mixed

# ROS bags: the same simulated run as a rawlog and as each driver's bag, mapped both ways.
BAGS="$WORK/bags"
mkdir -p "$BAGS"
for driver in range rflex rosaria; do
  have "$BAGS/$driver/map_converted.json" && continue
  "$SONAR_NN" simulate --plant "$WORK/plant2/plant/plant.yaml" --out "$BAGS/$driver" --bag "$BAGS/$driver.bag" --driver "$driver" > /dev/null
  "$SONAR_NN" map --rawlog "$BAGS/$driver/run.rawlog" --out "$BAGS/$driver/map_rawlog" > /dev/null
  "$SONAR_NN" map --bag "$BAGS/$driver.bag" --out "$BAGS/$driver/map_bag" > /dev/null
  "$SONAR_NN" convert --bag "$BAGS/$driver.bag" --out "$BAGS/$driver/converted.rawlog" > /dev/null
  "$SONAR_NN" map --rawlog "$BAGS/$driver/converted.rawlog" --out "$BAGS/$driver/map_converted" > /dev/null
  for m in map_rawlog map_bag map_converted; do
    "$SONAR_NN" eval --map "$BAGS/$driver/$m/map.yaml" --truth "$WORK/plant2/plant/truth.yaml" \
      --trajectory "$BAGS/$driver/truth_path.txt" --reference-map "$BAGS/$driver/map_rawlog/map.yaml" \
      > "$BAGS/$driver/$m.json" 2> /dev/null
  done
  echo "results: bag $driver" >&2
done
# A one-hour P3-DX RosAria bag: plant2's automatic path driven back and forth for an hour.
if ! have "$BAGS/hour/map/summary.json"; then
"$SONAR_NN" simulate --plant "$WORK/plant2/plant/plant.yaml" --robot "$ROOT/params/p3dx_front.yaml" --out "$BAGS/short" > /dev/null
/usr/bin/python3 - "$BAGS" <<'PY'
import sys
d = sys.argv[1]
rows = [l.split() for l in open(d + "/short/truth_path.txt") if l.strip() and not l.startswith("#")]
points = [(float(r[1]), float(r[2])) for r in rows][::15]
laps = int(3600.0 / float(rows[-1][0])) + 1
out = []
for lap in range(laps):
    out += points if lap % 2 == 0 else points[::-1]
open(d + "/hour_waypoints.txt", "w").write("".join("%.3f %.3f\n" % p for p in out))
PY
"$SONAR_NN" simulate --plant "$WORK/plant2/plant/plant.yaml" --robot "$ROOT/params/p3dx_front.yaml" \
  --trajectory "$BAGS/hour_waypoints.txt" --out "$BAGS/hour" --bag "$BAGS/hour.bag" --driver rosaria > /dev/null
"$SONAR_NN" map --bag "$BAGS/hour.bag" --robot "$ROOT/params/p3dx_front.yaml" --out "$BAGS/hour/map" > /dev/null
echo "results: one-hour bag" >&2
fi

echo "results: output dead zone ablation (validation plants)" >&2
have "$WORK/dead_zone.md" || "$ROOT/scripts/ablate_dead_zone.sh" "$WORK/dead_zone" "$WORK/dead_zone.md" > /dev/null

echo "results: occupied side's dead zone (validation plants)" >&2
have "$WORK/occupied_dead_zone.md" || "$ROOT/scripts/ablate_occupied_dead_zone.sh" "$WORK/occupied_dead_zone" "$WORK/occupied_dead_zone.md" > /dev/null

echo "results: occlusion (validation plants)" >&2
have "$WORK/occlusion.md" || "$ROOT/scripts/ablate_occlusion.sh" "$WORK/occlusion" "$WORK/occlusion.md" > /dev/null

echo "results: footprint clearing (validation plants)" >&2
have "$WORK/footprint_clearing.md" || "$ROOT/scripts/ablate_footprint_clearing.sh" "$WORK/footprint_clearing" "$WORK/footprint_clearing.md" > /dev/null

echo "results: explaining away (validation plants)" >&2
have "$WORK/explain_away.md" || "$ROOT/scripts/ablate_explain_away.sh" "$WORK/explain_away" "$WORK/explain_away.md" > /dev/null

echo "results: obstacles near walls in training (validation plants)" >&2
have "$WORK/training_obstacles.md" || "$ROOT/scripts/ablate_training_obstacles.sh" "$WORK/training_obstacles" "$WORK/training_obstacles.md" > /dev/null

echo "results: network size ablation (validation plants)" >&2
have "$WORK/network_size.md" || "$ROOT/scripts/ablate_network_size.sh" "$WORK/network_size" "$WORK/network_size.md" > /dev/null

echo "results: local map cell size (validation plants)" >&2
have "$WORK/local_map.md" || "$ROOT/scripts/ablate_local_map.sh" "$WORK/local_map" "$WORK/local_map.md" > /dev/null

echo "results: rings taken while turning (validation plants)" >&2
have "$WORK/ring_rotation.md" || "$ROOT/scripts/ablate_ring_rotation.sh" "$WORK/ring_rotation" "$WORK/ring_rotation.md" > /dev/null

echo "results: the pose graph's sub-maps (validation plants)" >&2
have "$WORK/pose_graph.md" || "$ROOT/scripts/ablate_pose_graph.sh" "$WORK/pose_graph" "$WORK/pose_graph.md" > /dev/null

echo "results: pose correction (held-out plants)" >&2
have "$WORK/pose_correction/pose_correction.md" || "$ROOT/scripts/evaluate_pose_correction.sh" "$WORK/pose_correction" > /dev/null

# corridor2 driven out and back with drifting odometry: its map from odometry's poses beside the
# pose graph's (walls the map misses in red).
C="$WORK/pose_correction/corridor-out-and-back"
for kind in raw graph; do
  title="raw odometry"
  [ "$kind" = graph ] && title="pose graph"
  "$SONAR_NN" eval --map "$C/$kind/map.yaml" --truth "$WORK/pose_correction/corridor2/plant/truth.yaml" \
    --trajectory "$C/run/truth_path.txt" --picture "$C/$kind/eval.png" --title "$title" > /dev/null 2>&1
done
"$SONAR_NN" montage "$C/raw/eval.png" "$C/graph/eval.png" --out "$ROOT/docs/img/pose_graph_out_and_back.png" > /dev/null

echo "results: benchmark" >&2
have "$WORK/bench.md" || "$SONAR_NN" bench --repetitions 5 --work "$WORK/bench" --out "$WORK/bench.md" --json "$WORK/bench.json" > /dev/null

/usr/bin/python3 - "$WORK" "$ROOT" > "$ROOT/docs/RESULTS.md" <<'PY'
import json, os, statistics, sys, re
work, root = sys.argv[1], sys.argv[2]
models = ["mlp", "mrpt", "mrpt-tuned", "rsl", "cone", "oracle"]
names = {"mlp": "MLP (learned)", "mrpt": "MRPT stock", "mrpt-tuned": "MRPT stock, tuned", "rsl": "range_sensor_layer",
         "cone": "classic cone", "oracle": "oracle"}
keys = ["wall_recall", "wall_precision", "free_recall", "false_free_rate", "balanced_accuracy", "auc", "brier"]
def load(name):
    return json.load(open(os.path.join(work, name, "compare", "compare.json")))["models"]
presets = ["plant1", "plant2", "plant3", "corridor1", "corridor2"]
randoms = sorted(d for d in os.listdir(work) if d.startswith("random-"))
model_file = open(os.path.join(root, "params", "b21_mlp.yaml")).read()
def prov(key):
    m = re.search(r"^  %s: (.*)$" % re.escape(key), model_file, re.M)
    return m.group(1).strip().strip("'\"") if m else "?"

print("# Results\n")
print("Generated by `scripts/results.sh` (every figure below comes from one run of it on a 2-core machine).\n")
print("## How the evaluation is made\n")
print("- Robot: `params/b21.yaml` (24 sonars, 15 degrees apart, 4 rings/s). Runs: `sonar_nn simulate` with the automatic")
print("  trajectory and seed 1; odometry noise-free, so every model sees the same poses and readings.")
print("- Plants: the five presets, and random plants with **evaluation seeds 1000-1004** in smooth, rough and mixed versions")
print("  (%d plants). The learned model was trained on seeds 0-47 and validated on 500-511 (with obstacles added near their walls); MRPT's tuned options were" % len(randoms))
print("  grid-searched on training seeds 20-22 (`params/mrpt_tuned.ini`). No evaluation seed was used for any choice.")
print("- Each plant: `sonar_nn compare --plant P/plant.yaml` maps the same rawlog with every model and scores all on the")
print("  same cells: truth cells within 1.44 m (the local map's half width) of the true path, occupied at P >= 0.65,")
print("  free at P <= 0.35, walls matched within one 5 cm cell. `false_free_rate` is the share of cells called free that")
print("  are walls or unobservable (behind walls, inside obstacles): the dangerous error specular sonar causes.\n")
print("| model | what it is |\n|---|---|")
print("| MLP (learned) | `params/b21_mlp.yaml`: the network on the 24 x 24 local map, Eq. 4, Bayes, with occlusion, footprint clearing and explaining away (below) |")
print("| MRPT stock | `COccupancyGridMap2D`'s own `CObservationRange` insertion with MRPT's default options, one observation per sonar |")
print("| MRPT stock, tuned | the same with its insertion options tuned on training plants |")
print("| range_sensor_layer | the analytic model of ROS costmap's range_sensor_layer (Ribo & Pinz), on the local map |")
print("| classic cone | Elfes / Moravec (Probabilistic Robotics Table 9.2), on the local map |")
print("| oracle | ideal ray-cast ranges in the true geometry from the same poses: the practical upper limit |\n")

def doors(s):  # the share of the plant's doorways the B21's footprint crosses, "-" without any
    return "-" if s.get("doorways_passable") is None else "%.3f" % s["doorways_passable"]

def table(rows):
    print("| plant | model | " + " | ".join(keys) + " | doorways_passable |")
    print("|---|---|" + "---|" * len(keys) + "---|")
    for plant, m, s in rows:
        print("| %s | %s | %s | %s |" % (plant, names[m], " | ".join("%.3f" % s[k] for k in keys), doors(s)))

print("## Presets\n")
table([(p, m, load(p)[m]) for p in presets for m in models])
print("\n![plant2 (smooth)](img/compare_plant2.png)\n")
print("![plant3 (rough)](img/compare_plant3.png)\n")
print("![corridor1 (one smooth, one rough wall)](img/compare_corridor1.png)\n")
print("Pictures: ground truth, then each model's map (grey = P(free)); true walls a map misses are red; the path is green.\n")

print("## Held-out random plants (seeds 1000-1004)\n")
print("Mean over the plants of each surface (spread: min-max). Doorways: of all the plants' doorways and openings,")
print("the share the B21's footprint crosses on cells the map calls free (then the worst plant's share).\n")
print("| surface | model | plants | " + " | ".join(keys) + " | doorways passable |")
print("|---|---|---|" + "---|" * len(keys) + "---|")
for surface in ["smooth", "rough", "mixed"]:
    sel = [r for r in randoms if r.endswith(surface)]
    for m in models:
        vals = [load(r)[m] for r in sel]
        cells = []
        for k in keys:
            xs = [v[k] for v in vals]
            cells.append("%.3f (%.3f-%.3f)" % (statistics.mean(xs), min(xs), max(xs)))
        counted = [v for v in vals if v.get("doorways_passable") is not None]
        total = sum(v["doorways"] for v in counted)
        passed = sum(round(v["doorways_passable"] * v["doorways"]) for v in counted)
        cells.append("%d of %d (worst %.2f)" % (passed, total, min(v["doorways_passable"] for v in counted)) if counted else "-")
        print("| %s | %s | %d | %s |" % (surface, names[m], len(sel), " | ".join(cells)))
print("\nEvery plant:\n")
table([(r, m, load(r)[m]) for r in randoms for m in models])

print("\n## Where the MLP loses\n")
print("Computed from the held-out means above: every figure where another sensor model (not the oracle) does better")
print("than the MLP on average (higher is better except false_free_rate and brier).\n")
lower_better = {"false_free_rate", "brier"}
for surface in ["smooth", "rough", "mixed"]:
    sel = [r for r in randoms if r.endswith(surface)]
    mean = {m: {k: statistics.mean(load(r)[m][k] for r in sel) for k in keys} for m in models}
    losses = []
    for k in keys:
        for m in models:
            if m in ("mlp", "oracle"):
                continue
            better = mean[m][k] < mean["mlp"][k] if k in lower_better else mean[m][k] > mean["mlp"][k]
            if better:
                losses.append("%s %s %.3f vs %.3f" % (names[m], k, mean[m][k], mean["mlp"][k]))
    print("- %s: %s" % (surface, "; ".join(losses) if losses else "none"))
print()
wp = {s: {m: statistics.mean(load(r)[m]["wall_precision"] for r in randoms if r.endswith(s)) for m in models} for s in ["smooth", "rough", "mixed"]}
print("Wall precision of the held-out means, the MLP's against the thinnest other sonar model's and the oracle's: " +
      "; ".join("%s %.3f against %s %.3f and %.3f" % (s, wp[s]["mlp"], names[max((m for m in models if m not in ("mlp", "oracle")), key=lambda m: wp[s][m])],
                max(wp[s][m] for m in models if m not in ("mlp", "oracle")), wp[s]["oracle"]) for s in ["smooth", "rough", "mixed"]) + ".\n")

print("## The sonar model\n")
print("A rotating transducer at (2.0, 1.5) in plant2 (smooth) and plant3 (rough), 1 degree steps (`sonar_nn simulate --scan`):")
print("flat Regions of Constant Depth and specular dropouts (max range) on smooth walls, readings near the nearest")
print("surface in the beam on rough ones.\n")
print("![scan plant2](img/scan_plant2.png)\n")
print("![scan plant3](img/scan_plant3.png)\n")

print("\n## The learned model on held-out local maps\n")
print("From the shipped model's provenance (`sonar_nn train`, seed %s, %s s of training): accuracy, balanced accuracy and" % (prov("seed"), prov("training_seconds")))
print("ROC AUC of P(occ) over the observable cells of 24 x 24 local maps of test plants (%s).\n" % prov("test_plants"))
print("| surface | model | accuracy | balanced accuracy | AUC |\n|---|---|---|---|---|")
for surface in ["smooth", "rough"]:
    for m in ["mlp", "cone"]:
        print("| %s | %s | %s | %s | %s |" % (surface, names[m], prov("test_%s_%s_accuracy" % (surface, m)),
              prov("test_%s_%s_balanced_accuracy" % (surface, m)), prov("test_%s_%s_auc" % (surface, m))))
print("\n`scripts/train_seeds.sh` repeats the training with seeds 1-3 and both feature encodings and prints mean and spread.\n")

print("## Occlusion (validation plants)\n")
print("Where the walls' thickness came from: without occlusion, of the 3675 cells the learned map of validation plant 500")
print("(smooth, B21) called occupied more than one cell from a wall, 3093 lay outside the building, behind the walls, and")
print("582 in front of them. No reading ever carries free evidence behind a wall, so whatever a ring puts there stays: the")
print("weak occupancy the network spreads along an echo's arc, Eq. 4's blend of a wall cell with the cell behind it, and")
print("the specular readings that come back too long from behind a wall (which also carve free space through it). The")
print("mapper therefore fuses nothing a ring says behind a surface the map already holds: a local cell whose line of sight")
print("from the robot (from the footprint's edge to the cell's centre) crosses a grid cell of log-odds at least the")
print("threshold is left at 0.5 (`--occlusion L` on `map` and `compare`, `occlusion_log_odds` in the .ini, `~occlusion_log_odds`")
print("on the node; 0 is off, the seed paper's configuration). By `scripts/ablate_occlusion.sh`, means over validation plants")
print("(random seeds 500-506) for the learned models of both robots, at the shipped dead zone of 0.15. The shipped 2.5")
print("(P = 0.92) keeps balanced accuracy within 0.001 of the best threshold on both robots; lower thresholds thin the")
print("walls further but lose wall recall on the P3-DX's rough walls, and with drifting odometry a lower threshold loses more.\n")
print(open(os.path.join(work, "occlusion.md")).read())
print("What it costs: a static world is assumed. A wall mapped at a drifted pose hides the wall's later, differently")
print("drifted sightings, so with noisy odometry the thin walls miss the true ones more often than thick smears do (wall")
print("recall and balanced accuracy fall, wall precision still rises), and an obstacle that moved away after it was mapped")
print("with certainty is cleared only through its own local cells. `--occlusion 0` restores the previous behaviour. The")
print("classic cone and range_sensor_layer models gain from it too (rough wall precision +0.06 to +0.15); they are")
print("scored without it everywhere else, as they are published.\n")

print("## Footprint clearing (validation plants)\n")
print("The robot's body stood on the cells along its path, so with the learned model the mapper calls them free and keeps")
print("them free whatever a later ring says (as costmap_2d's footprint clearing): the cells whose centres lie within the")
print("robot's clearing radius (the robot config's `clearing_radius`: the circle its body covers at any heading, 0.21 m on")
print("the P3-DX, whose box is 425 mm wide with the turning centre 210 mm behind its front; else `robot_radius`, the round")
print("B21's 0.265 m) of the path between consecutive rings, the rings' poses being the map's own (odometry's, or the")
print("corrected ones). It is the certainty a sonar lacks at short range: a jamb seen from the doorway, a smear left by an")
print("arc, a wall drawn a little too thick, none of it can close the space the robot drove through. `--footprint-clearing 0`")
print("(`footprint_clearing` in the .ini, `~footprint_clearing` on the node) leaves it to the sonar, the seed paper's")
print("configuration; the other models are mapped without it, as published. By `scripts/ablate_footprint_clearing.sh`, means")
print("over validation plants (random seeds 500-506), with the share of the cells under the robot along the path the map was")
print("made from (its frame) and along the true path that the map calls occupied. In simulation the learned map seldom puts")
print("a wall on the path (a few cells in ten thousand), so the scores do not move; with drifting odometry the cells under")
print("the true path that come out occupied are walls misplaced by the drift, which clearing in the map's frame cannot move.\n")
print(open(os.path.join(work, "footprint_clearing.md")).read())

print("## Explaining away (validation plants)\n")
print("A sonar echo comes from one surface somewhere on the reading's arc, but the learned model, like every cone model,")
print("gives the whole arc occupied evidence. Where the arc crosses a gap beside an obstacle at the same range (a box or a")
print("pillar near a wall), or runs across the free side of a wall seen obliquely, it fills free space that no later reading")
print("may clear: the robot sees into such a gap only from afar. With explaining away (`--explain-away S`, `explain_away` in")
print("the .ini, `~explain_away` on the node) the mapper looks, for each local cell the network calls occupied, along the arc")
print("through it (the circle about the robot at the cell's range, +- the sonar's main-lobe half angle): where the map already")
print("holds a surface surer than the cell's own by more than 1 in log-odds, that surface explains the echo and the cell's")
print("occupied log-odds are scaled by exp(-S x the excess). Free evidence is never scaled. By `scripts/ablate_explain_away.sh`:")
print("means over validation plants (random seeds 500-529) and six rooms written for it, whose obstacles stand 0.75-1.0 m")
print("from a wall or in a corner, with those gaps as doorways; then both P3-DX configurations on random seeds 500-509;")
print("then the B21 with drifting odometry on random seeds 500-505.")
print("The learned model does it at strength 0.3 by default (`--explain-away 0` is the seed paper's configuration): on the")
print("B21 it raised balanced accuracy in every group, by 0.0015-0.0046, for at most 0.003 of wall recall; strengths 1 and 2")
print("raise it further on rough walls and open more gaps beside obstacles, but cost smooth walls 0.008-0.014 of wall recall")
print("and add false free space. On the P3-DX, 0.3 raised balanced accuracy in five of its six groups (the front array's")
print("smooth plants: -0.0003) for at most 0.005 of wall recall. Like occlusion, it assumes good odometry: with drifting")
print("odometry (the last table, raw poses) a surface mapped at a drifted pose explains away true echoes, and 0.3 costs")
print("0.007 of balanced accuracy at a = 0.01 and 0.004 at a = 0.03. The other sections on validation plants chose their settings before it and were measured")
print("without it (`--explain-away 0`), as they were chosen.\n")
print(open(os.path.join(work, "explain_away.md")).read())

print("## Obstacles near walls in training (validation plants)\n")
print("Random plants keep their obstacles 0.9 m from the walls, so a network trained on them alone never sees a passage")
print("beside an obstacle that the robot could just take. `train --near-wall-obstacles N` adds N obstacles to each training")
print("and validation plant (cylinders of the random plants' radii, 0.1-0.3 m), each standing the robot's diameter")
print("plus 0.05-0.55 m from one wall and no nearer anything else; the shipped B21 model is trained with 2 (the P3-DX models")
print("with none). By `scripts/ablate_training_obstacles.sh`: three training seeds each, all else as the shipped recipe, on")
print("validation plants (random seeds 500-517) and the ten rooms of `scripts/validation_rooms.py --pockets` (the six above and")
print("four in which the passage beside a box leads into a pocket the robot sees only from afar).\n")
print(open(os.path.join(work, "training_obstacles.md")).read())

print("## The output dead zone (validation plants)\n")
print("The learned model's outputs within the dead zone of 0.5 fuse as 0.5, those beyond move that much towards it")
print("(`output_dead_zone` in the model file, `--dead-zone` to override; 0 is the seed paper's configuration). Its cause:")
print("the network answers about 0.45 for cells no reading says anything about (behind walls), and hundreds of rings of")
print("that add up to free space 30-55 cm behind the walls: every false-free cell of a P3-DX map of validation plant 501")
print("(rough) without it lay 6-11 cells from the nearest wall, outside the building. Means over validation plants")
print("(random seeds 500-506), by `scripts/ablate_dead_zone.sh`, without occlusion (the condition the zone was chosen in);")
print("the shipped models use 0.15, the largest zone whose balanced accuracy, averaged over both robots, was within 0.001")
print("of the best with the B21 model shipped before it was retrained with obstacles near walls (with today's, 0.15-0.25")
print("give the B21 the same balanced accuracy and the wider zones less false free space).\n")
print(open(os.path.join(work, "dead_zone.md")).read())

print("## The occupied side's dead zone (validation plants)\n")
print("The dead zone can be wider for outputs above 0.5 than below (`output_dead_zone_occupied` in the model file,")
print("`--dead-zone-occupied` on `map` and `compare`), by `scripts/ablate_occupied_dead_zone.sh`: the B21, means over")
print("validation plants (random seeds 500-506), without occlusion (as measured before it). The weak \"occupied\" (0.55-0.7) that the network spreads around an echo")
print("is what makes the walls thick: dropping it lets the free evidence next to the walls through (free recall +0.01 to")
print("+0.07) and sharpens the walls (wall precision +0.05 to +0.22); on rough walls balanced accuracy rises from 0.950 to")
print("0.963 (0.3) and 0.980 (0.4) with no false free space. But a smooth wall is seen only by the few readings that meet")
print("it square, and the network's answer there is just as weak: the same cut loses smooth walls (wall recall 0.964 at")
print("0.25, 0.846 at 0.35) and lets free space through them (false-free from 0.028 to 0.042-0.078). One setting cannot")
print("serve both surfaces, so the shipped model keeps one zone of 0.15 for both sides. The cause that remains is that the")
print("network's P(occupied) near a wall is equally weak for a specular wall and for the smear beside a rough one.")
print("Occlusion (above) removes most of that smear where it did the most harm, behind the walls, without this trade.\n")
print(open(os.path.join(work, "occupied_dead_zone.md")).read())

print("## Network size (validation plants)\n")
print("The B21 network trained with other hidden layers, all else as the shipped model (`scripts/ablate_network_size.sh`):")
print("means over validation plants (random seeds 500-506, without occlusion), and the per-ring insertion time of each in")
print("one bench run.")
print("The shipped 32,32 tanh network is kept: the smaller ones are faster but lose wall precision.\n")
print(open(os.path.join(work, "network_size.md")).read())
print("The insertion times above were measured before the fused forward kernel; `bench --nn-model FILE` times a network")
print("beside the shipped one with today's kernels.\n")

print("## Local map cell size (validation plants)\n")
print("The same network asked on a finer grid of the same 2.88 m local map (`map --local-map-cell-size`; it takes polar")
print("coordinates, so any cell centre is a valid query), by `scripts/ablate_local_map.sh`: means over validation plants")
print("(random seeds 500-506, without occlusion). Finer cells thin the walls a little (Eq. 4 over 12 cm cells smears each wall over two to")
print("three 5 cm cells) but let a little more free space through on smooth walls, and cost the network 4 x (6 cm) or")
print("9 x (4 cm) the cells: the shipped default stays at the seed paper's 12 cm. The cell size is one cause of the thick")
print("walls, not the main one.\n")
print(open(os.path.join(work, "local_map.md")).read())

print("## Rings taken while turning (validation plants)\n")
print("A ring's readings are taken bank by bank; those of the earlier banks are re-expressed along each sonar's axis at")
print("the ring's pose, so a ring taken during a turn in place (0.8 rad/s: 11 degrees over a B21 ring, 15 over a P3-DX")
print("cycle) puts part of its evidence several degrees off. Dropping rings that span more than a given rotation")
print("(`map --max-ring-rotation`), by `scripts/ablate_ring_rotation.sh`: means over validation plants (random seeds")
print("500-506, noise-free odometry, without occlusion). Dropping the turning rings (a quarter of them) sharpens the walls by 0.01-0.03 of")
print("wall precision, and costs up to 0.003 of balanced accuracy: the turn is one cause of the thick walls, a small one.")
print("The default stays at 20 degrees, which keeps every ring of these runs.\n")
print(open(os.path.join(work, "ring_rotation.md")).read())

print("## Pose graph (validation plants)\n")
print("`map --correct-poses --pose-graph` groups the rings into sub-maps, matches each against the two before it and up to six")
print("older ones whose centres lie within 3.5 m (a correlative search, +-0.4 m and +-6 degrees), adds heading-only")
print("constraints from the walls' directions between sub-maps 1, 2, 4, 8, ... apart (histograms of wall directions")
print("correlated; they need not overlap) and offsets along the walls' normals from the echoes' planes two sub-maps share,")
print("optimises the sub-maps' poses over odometry's constraints and these (Gauss-Newton,")
print("with a Cauchy kernel), with the odometry noise estimated from the run, and maps again at the corrected poses")
print("(README, \"Pose correction\"). Its settings were chosen on validation plants only (random seeds 500-535), by")
print("`scripts/ablate_pose_graph.sh`. The sub-map size (the first table, seeds 500-505, noise seed 1): 45 rings, chosen")
print("before the consistency check, when 30 cost exact runs 0.02, and kept after it because on seeds 506-517 with exact")
print("odometry (the third table, since extended to 535) 30 rings cost more. The match weight, at which the search posterior's spread is about a")
print("match's measured error, and the floor on a match's covariance (2 degrees, 10 cm), a little above the RMS error of")
print("matches between consecutive 45-ring sub-maps built from exact poses there (1.6 degrees, 8 cm): the learned maps of")
print("one place seen from two viewpoints differ, so two sub-maps align no better than that. The walls' directions came")
print("last: their histogram (gradient directions on occupied cells, after two binomial smoothings, smoothed by 2 degrees)")
print("was the best of ten variants by the error of pairs of sub-maps built from exact poses on seeds 500-505 (2.50")
print("degrees RMS; the others 2.53 to 4.52); their error model (each sub-map's own 1.8 degrees, each pair's 1.2) was fitted to")
print("those pairs on seeds 500-517 with exact odometry (2.7 degrees RMS). The echoes' planes were added to the histograms")
print("later (README: runs of one sonar's readings that fit a plane): with them those pairs are off by 0.85 degrees RMS, none")
print("of 451 beyond 6 degrees (18 of 486 before), and the model refitted to 0.52 and 0.47 degrees. A run is cut where its")
print("sonar has turned 5 degrees (without that cut the pairs were off by 2.0 degrees RMS, 11 beyond 6), each run and each")
print("sub-map's own error are widened by odometry's heading variance, and a peak within 2 degrees of the window's edge is")
print("refused: these were chosen on the drifting runs of seeds 500-517 and checked on seeds 518-535 (noise seed 1), where")
print("the graph had gone from 0.848 and 0.783 to 0.850 and 0.770 with the consistency check on every run and to 0.886 and")
print("0.799 with the check where odometry looks good (below). The odometry noise is then estimated from these")
print("directions rather than from the matches (with exact odometry the matches' shared bias on smooth walls read as")
print("drift), and where it says odometry drifts the sub-maps are made shorter, down to 20 rings (`--min-submap-rings`),")
print("by the rule in the README (no constant was fitted: the rule's 1.6 degrees is the match's measured error). The")
print("second table drives two validation corridors (written in the script, not presets) out and back, noise seeds 1-3:")
print("the search window between sub-maps adjacent in time, widened to three standard deviations of odometry's relative")
print("pose between them (`--submap-window`, default 3; 0: the fixed window), and fixed odometry noises. The consistency")
print("check (the corrected poses kept only if the maps of the run's two halves agree better at them than at odometry's;")
print("`--no-consistency-check` keeps them regardless) was added after the third table's plants, on which the unchecked")
print("graph once bent two smooth plants' exact trajectories by biased matches; since the echoes' planes it runs only where")
print("the noise estimated from the run is below 5e-4 (odometry that looks good; exact runs estimate 1e-5 to 4e-4), as at")
print("drifting poses it refused good corrections. The last table maps drifting runs on all")
print("eighteen plants with two noise seeds: the walls' directions and the sub-maps' length, each without the other.")
print("Its RMS position error is also given after the turn and shift that best fit each path onto the true one (`eval`'s")
print("`rms_position_error_aligned_m`, and that turn, `alignment_turn_deg`): about half of the graph's error, as of raw")
print("odometry's, is a turn of the whole path (0.84 and 1.39 degrees on average); what is left is the path's own shape error.")
print("The echoes' planes' offsets came last (README: a wall two sub-maps' runs both fit places them along its normal). Their")
print("gates (normals within 4 degrees, the foot within 15 cm of the other's line, the stretches of wall within 0.5 m) and")
print("the 1.5 cm allowed for walls that are not quite planes were set, not fitted; on the drifting runs of seeds 500-517 two")
print("variants were tried, 3 cm (0.9215 and 0.8768) and a 25 cm gate (0.9238 and 0.8795), against 0.9222 and 0.8772, and")
print("the settings stood. Anchoring the first sub-map at the first ring (half as long; the map's frame is odometry's there,")
print("exact) was tried against the turn of the whole path and made these runs worse (0.9077 and 0.8439). Then the noise")
print("estimate: with the planes, seed 524's exact run lost 0.033, its noise estimated at 0.005 from three false pairs of")
print("walls' directions 9 degrees off among twelve within 1.7 degrees, so it was corrected as drifting and not checked; each")
print("heading observation is now taken as possibly a false pair (one in ten, uniform over the window searched), and the")
print("exact runs lose 0.000 on average (worst 0.003) while the drifting runs go from 0.9222 and 0.8772 to 0.9244 and 0.8773.")
print("With all that, sub-maps of 45 rings always (the shortening rule off) map the drifting runs a little better at a = 0.01")
print("(0.929 against 0.924) and as well at a = 0.03 (0.876 against 0.877), with a larger RMS error there (0.145 against 0.126")
print("m) and a worse worst run (0.636 against 0.685): the rule stays, for odometry that drifts more than these runs'. The")
print("table runs the Pioneer 3-DX on the six rooms with both its arrays and with the front array alone: the graph's")
print("settings and error figures are the B21's, the sub-maps the robot's own sonars and network. With the full ring it")
print("corrects drift, less than for the B21 (with a few runs whose position error the graph makes worse); the front array")
print("sees half of what is around it and gains less, and its sub-maps' walls' directions")
print("from the learned maps are about twice as far off (5.4 degrees RMS between pairs of 45-ring sub-maps built from exact")
print("poses on seeds 500-517, against 2.7 for the B21 and 3.8 for both arrays, measured before the echoes' planes).\n")
print(open(os.path.join(work, "pose_graph.md")).read())

print("## Pose correction (held-out plants)\n")
print("Four corrections against raw odometry, by `scripts/evaluate_pose_correction.sh`: *matched*, `map --correct-poses` with")
print("its defaults (each ring's local map matched against the one map before it is fused); *lagged*, `map --correct-poses")
print("--correction-lag 20` (matched against a copy of the map taken 20 to 40 rings before, so that the rings just fused do")
print("not pull the match; the lag was chosen on validation plants 500-511, README \"Pose correction\", where it gained")
print("0.011 of balanced accuracy at a = 0.01 with the model shipped then; on the held-out plants below it does about what the matcher does); and *filtered*, `map")
print("--correct-poses --particles 50` (a Rao-Blackwellised particle filter: each particle a trajectory with a map of its")
print("own, moved by odometry with noise drawn from the motion model, weighed by the ring's local map against its map;")
print("the answer is the particle whose lineage fits best); and *graph*, `map --correct-poses --pose-graph` (sub-maps and a")
print("pose graph, offline; the section above). The B21 with odometry noise a on all four parameters, noise")
print("seeds 1-3 (means), balanced accuracy (BA) and the poses' RMS error against the truth; the first column is the same")
print("plant without noise. Then corridor2's 8 m leg driven out and back (a = 0.03): how far apart the two passes put the")
print("same wall points (1-6 m along the leg, both walls).\n")
print("The filter's settings (50 particles, noise 0.001 on each parameter, match weight 0.03, free cells counted only")
print("where they contradict an occupied one) were chosen on validation plants 500-506, where it took the RMS position")
print("error from 0.257 to 0.209 m at a = 0.01 and from 0.444 to 0.276 m at a = 0.03, but from 0 to 0.136 m with exact")
print("odometry (balanced accuracy 0.963 to 0.863; figures with footprint clearing, which came after the choice, and the")
print("B21 model shipped before it was retrained with obstacles near walls). On the held-out plants below it helps where drift is large or the")
print("robot comes back over its path (a = 0.03; the corridor driven out and back) and not at a = 0.01; with exact")
print("odometry the noise it draws is not all taken out again, though the consistency check (as after the pose graph:")
print("the filter's poses stand only if the run's halves agree better at them than at odometry's) now keeps odometry's")
print("poses on most exact runs. It is a sampler: its figures vary with its seed (three seeds on one plant2 run: 0.12 to")
print("0.33 m). It is therefore not the default.\n")
print(open(os.path.join(work, "pose_correction", "pose_correction.md")).read())
print("corridor2's long leg driven out and back with drifting odometry (a = 0.03, the run of the last table): the map made")
print("at odometry's poses and at the pose graph's, on the truth's frame (red: true walls the map misses; green: the true")
print("path).\n")
print("![corridor2 out and back with drifting odometry: the map at odometry's poses and at the pose graph's](img/pose_graph_out_and_back.png)\n")

print("## Pioneer 3-DX, front array only\n")
print("`params/p3dx_front.yaml` (8 sonars at +-10, +-30, +-50, +-90 degrees) and its shipped network")
print("`params/p3dx_front_mlp.yaml`; `sonar_nn compare --robot params/p3dx_front.yaml` on the presets the robot")
print("drives and three evaluation plants. `ff ratio` is the learned model's false-free rate over MRPT stock's.\n")
print("| plant | model | " + " | ".join(keys) + " |")
print("|---|---|" + "---|" * len(keys))
p3 = ["plant2", "corridor2", "random-1000-smooth", "random-1001-rough", "random-1002-mixed"]
def load_p3(name):
    return json.load(open(os.path.join(work, "p3dx", name, "compare", "compare.json")))["models"]
for p in p3:
    for m in ["mlp", "mrpt", "rsl", "cone", "oracle"]:
        print("| %s | %s | %s |" % (p, names[m], " | ".join("%.3f" % load_p3(p)[m][k] for k in keys)))
print("\n| plant | MLP balanced accuracy | MRPT stock | ff ratio |\n|---|---|---|---|")
for p in p3:
    a, b = load_p3(p)["mlp"], load_p3(p)["mrpt"]
    ratio = a["false_free_rate"] / b["false_free_rate"] if b["false_free_rate"] > 0 else float("nan")
    print("| %s | %.3f | %.3f | %.2f |" % (p, a["balanced_accuracy"], b["balanced_accuracy"], ratio))
print()

print("## ROS bags\n")
print("One simulated B21 run in plant2 written both as a rawlog and as each driver's bag (`simulate --bag --driver`),")
print("mapped with the learned model from the rawlog, from the bag (`map --bag`) and from the bag converted to a")
print("rawlog (`convert`). `mean |dP|` is over the cells either map knows, against the rawlog's map.\n")
print("| driver | input | mean abs dP | max abs dP | balanced_accuracy | wall_recall | false_free_rate |")
print("|---|---|---|---|---|---|---|")
for driver in ["range", "rflex", "rosaria"]:
    for m, label in [("map_rawlog", "rawlog"), ("map_bag", "map --bag"), ("map_converted", "convert, map --rawlog")]:
        j = json.load(open(os.path.join(work, "bags", driver, m + ".json")))
        print("| %s | %s | %.4f | %.3f | %.4f | %.4f | %.4f |" % (driver, label, j["reference"]["mean_abs_dp"], j["reference"]["max_abs_dp"],
              j["balanced_accuracy"], j["wall_recall"], j["false_free_rate"]))
hour = json.load(open(os.path.join(work, "bags", "hour", "map", "summary.json")))
print("\nA one-hour RosAria bag of a P3-DX (front array) driving plant2 back and forth: %.0f s of recording, %d clouds," % (hour["bag"]["duration_s"], hour["bag"]["sonar_messages"]))
print("%d rings: `map --bag` took **%.2f s** (%.0f times faster than real time) at %.1f MiB peak memory.\n" % (hour["rings"], hour["wall_clock_s"],
      hour["bag"]["duration_s"] / hour["wall_clock_s"], hour["peak_memory_mib"]))

print("## Benchmark (`sonar_nn bench`)\n")
print(open(os.path.join(work, "bench.md")).read().replace("## ", "### "))
PY
echo "results: wrote $ROOT/docs/RESULTS.md" >&2
