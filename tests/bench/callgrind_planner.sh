#!/usr/bin/env bash
# Instructions per re-plan (core::plan_path) in the planner's heaviest scenes, counted by
# callgrind (repeatable on a shared VM): "enclosed" (target inside a closed ring of 8 boxes, no
# path: every reachable node expanded) and "maze" (8 staggered walls, a path exists). Only
# plan_path is collected; the figure is total / calls.
# Usage: tests/bench/callgrind_planner.sh [build-dir] [calls]
set -euo pipefail
build=${1:-build/release}
calls=${2:-200}
exe="$build/tests/bench/cellguard-bench-core"
[ -x "$exe" ] || { echo "callgrind_planner.sh: $exe not built" >&2; exit 1; }
command -v valgrind >/dev/null || { echo "callgrind_planner.sh: valgrind not installed (toolchain/setup.sh)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for scene in enclosed maze; do
  valgrind --tool=callgrind --callgrind-out-file="$out/cg.$scene" --collect-atstart=no \
    --toggle-collect='cellguard::core::plan_path(*' "$exe" --callgrind-plan "$calls" --scene "$scene" >"$out/run.$scene" 2>"$out/log.$scene" ||
    { cat "$out/log.$scene" >&2; echo "callgrind_planner.sh: valgrind failed" >&2; exit 1; }
  t=$(grep -E '^summary:|^totals:' "$out/cg.$scene" | head -1 | awk '{print $2}')
  printf '{"scene": "%s", "calls": %s, "instructions_per_plan": %s, "result": "%s"}\n' "$scene" "$calls" \
    "$((t / calls))" "$(tr -d '\n' <"$out/run.$scene")"
done
