#!/usr/bin/env bash
# The README's test command: sets up a fresh Debian 12 machine, builds, and passes every test.
#   1. ASan + UBSan at -O1 (warnings as errors): every test, unit to process level.
#   2. TSan: the concurrent tests (rings, runtime, drivers' threads, DDS link).
#   3. core cross-compiled for aarch64 (with its purity check).
#   4. Release (warnings as errors): every test again, including the HIL scenarios, the
#      instruction budgets, the Debian packages and their installation on a Debian 12 root booted
#      under systemd-nspawn (tests/deploy/).
#   5. The libFuzzer targets (clang-14, ASan+UBSan), each for a short bounded time (SR-14);
#      CELLGUARD_FUZZ_SECONDS (default 10) per target. (Their seed and regression inputs are
#      replayed by CTest in 1 and 4.)
#   In 1 and 4 the tests labelled "cpu" (pure computation) run two at a time, all others alone;
#   the sanitizer builds carry line tables only (-g1: reports keep file:line, builds ~20% faster).
#   Each step's wall time is printed at the end.
#   6. The audit report (`cellguard audit`): requirement -> test matrix from the JUnit results of
#      1, 2 and 4, HIL verdicts and timing evidence, budgets, versions; build/ci/audit/audit.html.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${CELLGUARD_JOBS:-$(nproc)}

# Each step's wall time, printed when the next starts and as a table at the end (also when a step
# fails: the table then ends with the step that failed).
t_all=$(date +%s)
t_step=$t_all
cur=""
times=""
step() {
  local now
  now=$(date +%s)
  [ -z "$cur" ] || times+=$(printf '%6d s  %s' $((now - t_step)) "$cur")$'\n'
  cur="$*"
  t_step=$now
  printf '\n=== %s (at %d s) ===\n' "$*" $((now - t_all))
}
step_times() {
  local rc=$? now
  now=$(date +%s)
  [ -z "$cur" ] || times+=$(printf '%6d s  %s%s' $((now - t_step)) "$cur" "$([ $rc -eq 0 ] || echo '  (FAILED)')")$'\n'
  printf '\ntest.sh: wall time per step (total %d s):\n%s' $((now - t_all)) "$times"
}
trap step_times EXIT
# The tests labelled "cpu" (pure computation: unit and data tests, lint, fuzz replays) run two at
# a time, every other test (threads, clocks, processes, network, HIL) alone: ctest_tree PRESET.
# Both passes run even when the first fails; the step fails if either did.
ctest_tree() {
  local rc=0
  ctest --preset "$1" -L '^cpu$' -j 2 --output-junit junit-cpu.xml || rc=$?
  ctest --preset "$1" -LE '^cpu$' -j 1 --output-junit junit.xml || rc=$?
  return $rc
}

step "setup: Debian packages"
./toolchain/setup.sh
# The shipped cell runs secured: its PKI beside config/cell.yaml, made when missing (SR-13).
./toolchain/make-pki.sh config/security

step "1/6 ASan+UBSan build and tests"
cmake --preset ci-asan >/dev/null
cmake --build --preset ci-asan -j "$jobs"
ctest_tree ci-asan

step "2/6 TSan build and concurrent tests"
cmake --preset ci-tsan >/dev/null
cmake --build --preset ci-tsan -j "$jobs" --target cellguard_concurrent_tests
ctest --preset ci-tsan -j 1 --output-junit junit.xml

step "3/6 core cross-compiled for aarch64"
cmake --preset aarch64-core >/dev/null
cmake --build --preset aarch64-core -j "$jobs"
file build/aarch64-core/core/libcellguard_core.a | head -1 || true
aarch64-linux-gnu-objdump -f build/aarch64-core/core/CMakeFiles/cellguard_core.dir/src/supervisor.cpp.o | grep -q aarch64

step "4/6 Release build and tests (HIL scenarios included)"
cmake --preset ci >/dev/null
cmake --build --preset ci -j "$jobs"
ctest_tree ci

step "5/6 fuzz targets, ${CELLGUARD_FUZZ_SECONDS:-10} s each (libFuzzer, clang-14, ASan+UBSan)"
./tests/fuzz/run.sh "${CELLGUARD_FUZZ_SECONDS:-10}"

step "6/6 audit report"
# Every requirement is traced (SR-13/14 by issue 11's tests, SR-15 by issue 13's network tests).
# The gate accepts exactly the requirements listed here as untraced (set the variable to name
# one while its tests are being written); the audit itself fails for any untraced one.
CELLGUARD_AUDIT_EXPECT_UNTRACED=${CELLGUARD_AUDIT_EXPECT_UNTRACED-""}
ctest --test-dir build/ci --show-only=json-v1 >build/ci/ctest-tests.json
audit_rc=0
build/ci/apps/cellguard audit --out build/ci/audit --ctest-json build/ci/ctest-tests.json \
  --junit asan=build/ci-asan/junit-cpu.xml --junit asan=build/ci-asan/junit.xml --junit tsan=build/ci-tsan/junit.xml \
  --junit release=build/ci/junit-cpu.xml --junit release=build/ci/junit.xml \
  --hil build/ci/hil-out --instructions build/ci/instruction_counts.json --budgets toolchain/budgets.yaml \
  --config config/cell.yaml || audit_rc=$?
[ "$audit_rc" -le 1 ] || { echo "test.sh: cellguard audit could not run (exit $audit_rc)" >&2; exit 1; }
/usr/bin/python3 toolchain/audit_gate.py build/ci/audit/audit.json "$CELLGUARD_AUDIT_EXPECT_UNTRACED"

step "all tests passed"
cur=""
