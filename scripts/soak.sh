#!/usr/bin/env bash
# Node soak: mapper_node fed by sim_node for hours of robot time, clean and with bursts of
# malformed messages; prints memory, messages and the final map scores (Markdown).
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() {
  cat <<USAGE
Usage: scripts/soak.sh [ROBOT_HOURS] [RATE] [WORK_DIR]
Runs sim_node (plant2, looping, RATE times real time) into mapper_node for ROBOT_HOURS of robot
time, twice: clean, and with a burst every 5 s of 300 malformed Range messages (NaN, +-Inf,
negative and huge ranges, unknown, empty, huge and odd frame ids) and 20 TF messages (NaN
translation, stamps at the end of ros::Time, stamps an hour back as when a bag loops). Samples the node's resident memory every
10 s, saves and scores its map at the end, and prints a table. Needs the build (scripts/setup.sh).
  ROBOT_HOURS  default 3
  RATE         time acceleration, default 40 (3 robot hours: 4.5 minutes a run)
  WORK_DIR     default: a new temporary directory
USAGE
}
case "${1:-}" in -h|--help) usage; exit 0 ;; -*) echo "soak.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;; esac
[ $# -le 3 ] || { echo "soak.sh: at most three arguments" >&2; usage >&2; exit 2; }
HOURS="${1:-3}"; RATE="${2:-40}"
[[ "$HOURS" =~ ^[0-9]+(\.[0-9]+)?$ ]] || { echo "soak.sh: ROBOT_HOURS: '$HOURS' is not a number" >&2; exit 2; }
[[ "$RATE" =~ ^[0-9]+(\.[0-9]+)?$ ]] || { echo "soak.sh: RATE: '$RATE' is not a number" >&2; exit 2; }
[ -f "$ROOT/install/setup.bash" ] || { echo "soak.sh: no build (run scripts/setup.sh first)" >&2; exit 2; }
export PATH="/usr/bin:$PATH"
# shellcheck disable=SC1091
set +u; source "$ROOT/install/setup.bash"
exec /usr/bin/python3 "$ROOT/test/ros/soak.py" "$HOURS" "$RATE" ${3:+"$3"}
