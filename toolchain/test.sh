#!/usr/bin/env bash
# The README's test command: sets up a fresh Debian 12 machine, builds, and passes every test.
#   1. ASan + UBSan (warnings as errors): every test, unit to process level.
#   2. TSan: the concurrent tests (rings, runtime, drivers' threads, DDS link).
#   3. core cross-compiled for aarch64 (with its purity check).
#   4. Release (warnings as errors): every test again, including the HIL scenarios.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${CELLGUARD_JOBS:-$(nproc)}

step() { printf '\n=== %s ===\n' "$*"; }

step "setup: Debian packages"
./toolchain/setup.sh

step "1/4 ASan+UBSan build and tests"
cmake --preset ci-asan >/dev/null
cmake --build --preset ci-asan -j "$jobs"
ctest --preset ci-asan -j 1

step "2/4 TSan build and concurrent tests"
cmake --preset ci-tsan >/dev/null
cmake --build --preset ci-tsan -j "$jobs" --target cellguard_concurrent_tests
ctest --preset ci-tsan -j 1

step "3/4 core cross-compiled for aarch64"
cmake --preset aarch64-core >/dev/null
cmake --build --preset aarch64-core -j "$jobs"
file build/aarch64-core/core/libcellguard_core.a | head -1 || true
aarch64-linux-gnu-objdump -f build/aarch64-core/core/CMakeFiles/cellguard_core.dir/src/supervisor.cpp.o | grep -q aarch64

step "4/4 Release build and tests (HIL scenarios included)"
cmake --preset ci >/dev/null
cmake --build --preset ci -j "$jobs"
ctest --preset ci -j 1

step "all tests passed"
