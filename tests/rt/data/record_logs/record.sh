#!/usr/bin/env bash
# Re-records the record-log test data (README.md here) with one build's rig, controller and
# robot interface, then checks that each new log replays bit for bit with that build.
#   tests/rt/data/record_logs/record.sh BUILD_DIR [CELL_YAML]
# Run it when a change deliberately alters core's decisions (CONVENTIONS 4) and say so in the
# commit; the format-readability test keeps reading whatever logs are here.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "${1:?usage: record.sh BUILD_DIR [CELL_YAML]}" && pwd)
cell=${2:-$here/../../../../config/cell.yaml}
out=$(mktemp -d /tmp/cellguard-record-logs.XXXXXX)
trap 'rm -rf "$out"' EXIT
# The verdicts are not the point of these runs; the logs are.
"$build/hil/cellguard-hil" run "$here"/scenarios/*.yaml --config "$cell" --out "$out" --no-plots --no-progress \
  --controller "$build/apps/cellguard" --robot "$build/apps/cellguard-robot" || true
for s in "$here"/scenarios/*.yaml; do
  n=$(basename "$s" .yaml)
  cp "$out/$n/controller.rec" "$here/$n.rec"
  "$build/apps/cellguard" replay "$here/$n.rec"
done
ls -l "$here"/*.rec
