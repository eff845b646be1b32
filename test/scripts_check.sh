#!/usr/bin/env bash
# Every script answers --help without doing any work, refuses unknown options with exit 2,
# and checks its arguments before long work. Prints 'N passed, N failed'.
set -u
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SCRATCH="$(mktemp -d)"
trap 'rm -rf "$SCRATCH"' EXIT
passed=0 failed=0
check() {  # description, then a command that must succeed
  local what="$1"; shift
  if "$@"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAILED: $what" >&2; fi
}
before=$(cd "$ROOT" && ls -A)
for s in "$ROOT"/scripts/*.sh; do
  name=$(basename "$s")
  out=$(cd "$SCRATCH" && bash "$s" --help 2>&1); rc=$?
  check "$name --help exits 0" test $rc -eq 0
  check "$name --help prints its usage" grep -q "^Usage: scripts/$name" <<< "$out"
  (cd "$SCRATCH" && bash "$s" --no-such-option > /dev/null 2>&1); rc=$?
  check "$name --no-such-option exits 2" test $rc -eq 2
done
check "no --help created anything in the checkout" test "$before" = "$(cd "$ROOT" && ls -A)"
check "no --help created anything in the working directory" test -z "$(ls -A "$SCRATCH")"
# Arguments checked before any work.
(bash "$ROOT/scripts/train_seeds.sh" "$SCRATCH/t" 1 x > /dev/null 2>&1); rc=$?
check "train_seeds.sh refuses a seed that is not a number" test $rc -eq 2
check "train_seeds.sh wrote nothing for it" test ! -e "$SCRATCH/t"
(SEEDS="1000 7" bash "$ROOT/scripts/evaluate_maps.sh" "$SCRATCH/e" > /dev/null 2>&1); rc=$?
check "evaluate_maps.sh refuses a training seed" test $rc -eq 2
check "evaluate_maps.sh wrote nothing for it" test ! -e "$SCRATCH/e"
(SEEDS="1000 7" bash "$ROOT/scripts/evaluate_pose_correction.sh" "$SCRATCH/pc" > /dev/null 2>&1); rc=$?
check "evaluate_pose_correction.sh refuses a training seed" test $rc -eq 2
check "evaluate_pose_correction.sh wrote nothing for it" test ! -e "$SCRATCH/pc"
(bash "$ROOT/scripts/fuzz.sh" 1 no_such_harness > /dev/null 2>&1); rc=$?
check "fuzz.sh refuses an unknown harness" test $rc -eq 2
(bash "$ROOT/scripts/fuzz.sh" soon > /dev/null 2>&1); rc=$?
check "fuzz.sh refuses a time that is not a number" test $rc -eq 2
if [ -f "$ROOT/install/setup.bash" ]; then
  (bash "$ROOT/scripts/evaluate_maps.sh" "$SCRATCH/m" "mlp magic" > /dev/null 2>&1); rc=$?
  check "evaluate_maps.sh refuses an unknown model" test $rc -eq 2
  check "evaluate_maps.sh wrote nothing for it" test ! -e "$SCRATCH/m"
fi
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
