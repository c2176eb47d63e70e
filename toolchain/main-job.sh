#!/usr/bin/env bash
# The README's first command: sets up a fresh Debian 12 machine, builds cellguard (Release) and
# runs the main job on the embedded default: the HIL rig with the simulated robot and sensors,
# every shipped scenario, over real DDS on loopback (DDS Security on: the cell's PKI in config/security,
# made when missing), with config/cell.yaml. Prints the summary
# table; exits non-zero if any scenario's verdict fails. Results in out/hil/.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${CELLGUARD_JOBS:-$(nproc)}
./toolchain/setup.sh
# The shipped cell runs secured: its PKI beside config/cell.yaml, made when missing (SR-13).
./toolchain/make-pki.sh config/security
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
out=${CELLGUARD_OUT:-out/hil}
mkdir -p "$out"
# First entry of the timing evidence: core's instructions per full step (callgrind, repeatable).
./tests/bench/callgrind_core.sh build/release 2000 "$out/core_step_instructions.json" >/dev/null
exec ./build/release/hil/cellguard-hil run hil/scenarios/*.yaml --config config/cell.yaml --out "$out" \
  --core-instructions "$out/core_step_instructions.json" "$@"
