#!/usr/bin/env bash
# Instructions per full supervisor step (16 obstacles, 2 persons x 15 joints), counted by
# callgrind: repeatable on a shared VM where wall-clock is not. Only Supervisor::step is
# collected; the warm-up and scene filling are excluded.
# Usage: tests/bench/callgrind_core.sh [build-dir] [steps]   (build-dir default build/release)
set -euo pipefail
build=${1:-build/release}
steps=${2:-2000}
exe="$build/tests/bench/cellguard-bench-core"
[ -x "$exe" ] || { echo "callgrind_core.sh: $exe not built" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$out/cg.out" --collect-atstart=no \
  --toggle-collect='cellguard::core::Supervisor::step(*' "$exe" --callgrind-steps "$steps" >/dev/null 2>"$out/log"
total=$(grep -E '^summary:|^totals:' "$out/cg.out" | head -1 | awk '{print $2}')
[ -n "$total" ] || { cat "$out/log" >&2; echo "callgrind_core.sh: no count" >&2; exit 1; }
per=$((total / steps))
printf '{"core_step_instructions": %d, "steps": %d, "total_instructions": %d}\n' "$per" "$steps" "$total"
