#!/usr/bin/env bash
# Instructions per full supervisor step (16 obstacles, 2 persons x 15 joints), counted by
# callgrind: repeatable on a shared VM where wall-clock is not. Only Supervisor::step is
# collected. The benchmark's warm-up (1000 steps, also Supervisor::step) is collected too, so
# the figure is the difference of two runs divided by the difference of their step counts:
# the steady-state cost of one step, warm-up and scene filling excluded.
# Usage: tests/bench/callgrind_core.sh [build-dir] [steps] [out.json] [full|worst|hands]
#   build-dir default build/release; steps default 2000; the JSON line goes to stdout, and to
#   out.json when given (the first entry of the timing evidence: the HIL rig and
#   rt/tools/evidence_report.py take it with --core-instructions). Scene "full" (default) is the
#   benchmark cell above; "worst" is SSM's worst case (4 tracked + 4 unknown persons x 15 joints,
#   16 blobs taken for humans, 8 link capsules: every constraint of capacity.hpp); "hands" is the
#   unseen-hand rule's worst case (the same persons without hands, 16 blobs beyond their reach).
set -euo pipefail
build=${1:-build/release}
steps=${2:-2000}
scene=${4:-full}
case "$scene" in
  full) scene_text="16 obstacles, 2 persons x 15 joints, robot moving, supervisor active" ;;
  worst) scene_text="SSM worst case: 4 tracked + 4 unknown persons x 15 joints, 16 human blobs, 8 link capsules" ;;
  hands) scene_text="unseen-hand worst case: 4 tracked + 4 unknown persons x 13 joints (no hands), 16 blobs beyond reach, 8 link capsules" ;;
  *) echo "callgrind_core.sh: scene must be full, worst or hands" >&2; exit 1 ;;
esac
exe="$build/tests/bench/cellguard-bench-core"
[ -x "$exe" ] || { echo "callgrind_core.sh: $exe not built" >&2; exit 1; }
[ "$steps" -ge 100 ] 2>/dev/null || { echo "callgrind_core.sh: steps must be an integer >= 100" >&2; exit 1; }
command -v valgrind >/dev/null || { echo "callgrind_core.sh: valgrind not installed (toolchain/setup.sh)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
count() {  # $1 = steps; prints the instructions collected in Supervisor::step
  valgrind --tool=callgrind --callgrind-out-file="$out/cg.$1" --collect-atstart=no \
    --toggle-collect='cellguard::core::Supervisor::step(*' "$exe" --callgrind-steps "$1" --scene "$scene" >/dev/null 2>"$out/log.$1" ||
    { cat "$out/log.$1" >&2; echo "callgrind_core.sh: valgrind failed" >&2; exit 1; }
  local t
  t=$(grep -E '^summary:|^totals:' "$out/cg.$1" | head -1 | awk '{print $2}')
  [ -n "$t" ] || { cat "$out/log.$1" >&2; echo "callgrind_core.sh: no count" >&2; exit 1; }
  echo "$t"
}
base=$((steps / 4))
t_base=$(count "$base")
t_full=$(count "$((base + steps))")
per=$(((t_full - t_base) / steps))
[ "$per" -gt 0 ] || { echo "callgrind_core.sh: non-positive count ($t_base, $t_full)" >&2; exit 1; }
line=$(printf '{"core_step_instructions": %d, "steps": %d, "runs_total_instructions": [%d, %d], "scene": "%s", "tool": "valgrind --tool=callgrind, Supervisor::step only, difference of two runs"}' \
  "$per" "$steps" "$t_base" "$t_full" "$scene_text")
echo "$line"
if [ -n "${3:-}" ]; then echo "$line" > "$3"; fi
