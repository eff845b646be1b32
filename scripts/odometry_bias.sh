#!/usr/bin/env bash
# The pose graph under odometry's systematic error (a differential drive's calibration: every
# turn a few per cent long or short, a heading gained per metre driven), with and without the
# bias fitted to the graph (map --odometry-bias-rounds), on validation plants, for the B21 and
# the Pioneer 3-DX; and the same two on runs with random odometry noise alone, where there is no
# bias to find.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<EOF
Usage: scripts/odometry_bias.sh [OUT_DIR]
Simulates the B21 and the P3-DX (both arrays) on validation plants (random seeds 500-517, never
an evaluation seed) with odometry that is
  bias       every turn 2% long, distances 1% long, 0.5 deg gained per metre (simulate
             --odometry-bias 0.02,0.01,0.5), noise seed 1;
  bias-2     every turn 3% short, distances 2% long, 1 deg lost per metre (-0.03,0.02,-1), seed 1;
  bias+noise the first bias and random noise a = 0.01 on all four parameters, seeds 1 and 2;
  noise      random noise a = 0.03 alone, seeds 1 and 2;
  exact      exact odometry, seed 1;
and maps each run at odometry's poses, with map --correct-poses --pose-graph
--odometry-bias-rounds 0 (the graph alone) and with the default (the bias fitted and corrected
where significant). Prints the mean balanced accuracy, the worst, the runs more than 0.005 below
the graph alone and the RMS position and heading error (Markdown), and writes
OUT_DIR/odometry_bias.md.
  OUT_DIR  where the runs go (default: out/odometry_bias); runs already there are reused
Takes about 12 minutes on 2 cores.
EOF
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "odometry_bias.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 1 ] || { echo "odometry_bias.sh: at most one argument" >&2; usage >&2; exit 2; }
OUT="${1:-$ROOT/out/odometry_bias}"
[ -f "$ROOT/install/setup.bash" ] || { echo "odometry_bias.sh: not built yet; run scripts/setup.sh first" >&2; exit 2; }
SONAR_NN="$ROOT/scripts/sonar_nn"
mkdir -p "$OUT"
SURFACES=(smooth rough mixed)

# one ROBOT PLANT_DIR RUN_DIR CASE NOISE_SEED: simulates the run and maps it the three ways.
one() {
  local robot=$1 p=$2 d=$3 kind=$4 s=$5 bias=0,0,0 noise=0,0,0,0
  case $kind in
    bias) bias=0.02,0.01,0.5 ;;
    bias-2) bias=-0.03,0.02,-1 ;;
    bias+noise) bias=0.02,0.01,0.5; noise=0.01,0.01,0.01,0.01 ;;
    noise) noise=0.03,0.03,0.03,0.03 ;;
    exact) ;;
  esac
  [ -f "$d/run/run.rawlog" ] || "$SONAR_NN" simulate --robot "$robot" --plant "$p/plant.yaml" --seed "$s" \
    --odometry-noise "$noise" --odometry-bias "$bias" --out "$d/run" > /dev/null
  local arm
  for arm in raw graph_alone graph; do
    [ -f "$d/$arm/score.json" ] && continue
    case $arm in
      raw) "$SONAR_NN" map --rawlog "$d/run/run.rawlog" --robot "$robot" --out "$d/$arm" > /dev/null ;;
      graph_alone) "$SONAR_NN" map --rawlog "$d/run/run.rawlog" --robot "$robot" --correct-poses --pose-graph \
                     --odometry-bias-rounds 0 --out "$d/$arm" > /dev/null ;;
      graph) "$SONAR_NN" map --rawlog "$d/run/run.rawlog" --robot "$robot" --correct-poses --pose-graph --out "$d/$arm" > /dev/null ;;
    esac
    "$SONAR_NN" eval --map "$d/$arm/map.yaml" --truth "$p/truth.yaml" --trajectory "$d/run/truth_path.txt" \
      --estimated-trajectory "$d/$arm/trajectory.txt" > "$d/$arm/score.json.tmp" 2> /dev/null
    mv "$d/$arm/score.json.tmp" "$d/$arm/score.json"
  done
}
RUNS=""
for seed in $(seq 500 517); do
  case $seed in 500|503) surface=smooth ;; 501|504) surface=rough ;; 502|505) surface=mixed ;; *) surface=${SURFACES[$((seed % 3))]} ;; esac
  p="$OUT/plant-$seed"
  [ -f "$p/truth.yaml" ] || "$SONAR_NN" plant --random "$seed" --surface "$surface" --out "$p" > /dev/null
  for robot in b21 p3dx; do
    jobs=()
    for c in bias:1 bias-2:1 bias+noise:1 bias+noise:2 noise:1 noise:2 exact:1; do
      d="$OUT/$robot/$seed/${c%%:*}-s${c##*:}"
      RUNS="$RUNS $d"
      one "$robot.yaml" "$p" "$d" "${c%%:*}" "${c##*:}" &
      jobs+=($!)
      # Two at a time.
      if [ ${#jobs[@]} -ge 2 ]; then wait "${jobs[0]}"; jobs=("${jobs[@]:1}"); fi
    done
    for j in "${jobs[@]}"; do wait "$j"; done
  done
  echo "odometry_bias: plant $seed" >&2
done
# shellcheck disable=SC2086
/usr/bin/python3 - $RUNS <<'PY' | tee "$OUT/odometry_bias.md"
import json, statistics, sys
runs = sys.argv[1:]
cases = [("bias", "every turn 2% long, distances 1% long, 0.5 deg/m"), ("bias-2", "every turn 3% short, distances 2% long, -1 deg/m"),
         ("bias+noise", "the first bias and noise a = 0.01"), ("noise", "noise a = 0.03 alone"), ("exact", "exact odometry")]
arms = [("raw", "odometry"), ("graph_alone", "graph alone"), ("graph", "graph, bias fitted")]
print("| robot | validation runs (seeds 500-517) | n | " + " | ".join("%s: BA, worst" % a[1] for a in arms) +
      " | runs below the graph alone | RMS position (m), heading (deg): graph alone, bias fitted | bias fitted on |")
print("|---|---|---|" + "---|" * len(arms) + "---|---|---|")
for robot, name in (("b21", "B21"), ("p3dx", "P3-DX")):
    for case, label in cases:
        ds = [d for d in runs if "/%s/" % robot in d and d.rsplit("/", 1)[1].rsplit("-s", 1)[0] == case]
        if not ds: continue
        score = {a: [json.load(open("%s/%s/score.json" % (d, a))) for d in ds] for a, _ in arms}
        cells = []
        for a, _ in arms:
            ba = [x["balanced_accuracy"] for x in score[a]]
            cells.append("%.4f, %.3f" % (statistics.mean(ba), min(ba)))
        below = sum(1 for x, y in zip(score["graph"], score["graph_alone"]) if x["balanced_accuracy"] < y["balanced_accuracy"] - 0.005)
        err = lambda a: "%.3f, %.2f" % (statistics.mean(x["rms_position_error_m"] for x in score[a]),
                                        statistics.mean(x["rms_heading_error_deg"] for x in score[a]))
        fitted = sum(1 for d in ds if json.load(open(d + "/graph/summary.json"))["pose_graph"]["odometry_bias"]["rounds"] > 0)
        print("| %s | %s | %d | %s | %d | %s; %s | %d |" % (name, label, len(ds), " | ".join(cells), below, err("graph_alone"), err("graph"), fitted))
PY
