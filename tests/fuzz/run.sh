#!/usr/bin/env bash
# tests/fuzz/run.sh SECONDS [TARGET...]
#   Builds the libFuzzer targets (preset `fuzz`: clang-14, -fsanitize=fuzzer,address,undefined)
#   and runs each (or the named ones) for SECONDS, one after the other, from its seed corpus
#   (tests/fuzz/corpus/<target> plus the project files listed in tests/fuzz/CMakeLists.txt) and
#   its regression inputs. A crash, hang (> 10 s per input), leak, sanitizer report or violated
#   property fails the run; the input that caused it is kept in out/fuzz/ (CELLGUARD_FUZZ_OUT)
#   and must become a regression input (tests/fuzz/regressions/<target>/) with its fix.
#   Prints per target: executions, executions per second, coverage (edges) and features, and
#   writes out/fuzz/summary.json. New corpus entries go to /tmp/cellguard-fuzz/<target>
#   (CELLGUARD_FUZZ_WORK), not into the repository.
#   CELLGUARD_FUZZ_NICE=N runs the fuzzers under nice -n N (long runs beside timing runs).
set -euo pipefail
cd "$(dirname "$0")/../.."
secs=${1:?usage: tests/fuzz/run.sh SECONDS [TARGET...]}
shift
[[ "$secs" =~ ^[0-9]+$ ]] || { echo "run.sh: SECONDS must be a whole number" >&2; exit 2; }
jobs=${CELLGUARD_JOBS:-$(nproc)}
work=${CELLGUARD_FUZZ_WORK:-/tmp/cellguard-fuzz}
out=${CELLGUARD_FUZZ_OUT:-out/fuzz}
nice_n=${CELLGUARD_FUZZ_NICE:-0}

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$jobs"
list=build/fuzz/fuzz_targets.txt
[ -s "$list" ] || { echo "run.sh: $list missing (configure failed?)" >&2; exit 1; }
mkdir -p "$out" "$work"

want=("$@")
selected() {
  [ ${#want[@]} -eq 0 ] && return 0
  local w
  for w in "${want[@]}"; do [ "$w" = "$1" ] && return 0; done
  return 1
}

failed=0
json="["
printf '%-14s %6s %12s %9s %7s %8s %7s  %s\n' target seconds executions exec/s cov features corpus result
while IFS='|' read -r name exe seeds; do
  [ -n "$name" ] || continue
  selected "$name" || continue
  corpus=$work/$name
  mkdir -p "$corpus"
  regress=tests/fuzz/regressions/$name
  extra=()
  [ -d "$regress" ] && extra+=("$regress")
  # libFuzzer reads corpus folders; single seed files are copied into the working corpus.
  for s in $seeds; do
    if [ -d "$s" ]; then extra+=("$s"); elif [ -f "$s" ]; then cp -f "$s" "$corpus/"; fi
  done
  log=$out/$name.log
  rm -f "$out/$name-"*  # artifacts of an earlier run
  set +e
  nice -n "$nice_n" "$exe" "$corpus" "${extra[@]}" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2560 \
    -print_final_stats=1 -close_fd_mask=1 -artifact_prefix="$out/$name-" > "$log" 2>&1
  rc=$?
  set -e
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\)\/.*/\1/p' <<<"$last")
  result=ok
  if [ $rc -ne 0 ]; then
    result="FAILED (exit $rc; $(ls "$out/$name-"* 2>/dev/null | head -1 || echo 'see log'); log $log)"
    failed=1
  fi
  printf '%-14s %6s %12s %9s %7s %8s %7s  %s\n' "$name" "$secs" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" \
    "${corp:-?}" "$result"
  [ "$json" = "[" ] || json+=","
  json+=$(printf '\n  {"target": "%s", "seconds": %s, "executions": %s, "exec_per_sec": %s, "coverage": %s, "features": %s, "corpus": %s, "ok": %s}' \
    "$name" "$secs" "${execs:-0}" "${rate:-0}" "${cov:-0}" "${ft:-0}" "${corp:-0}" "$([ $rc -eq 0 ] && echo true || echo false)")
done < "$list"
json+=$'\n]'
echo "$json" > "$out/summary.json"
if [ $failed -ne 0 ]; then
  echo "run.sh: a fuzz target failed; the offending input is in $out/ (make it a regression input with its fix)" >&2
  exit 1
fi
echo "run.sh: every target ran ${secs} s without a finding (summary: $out/summary.json)"
