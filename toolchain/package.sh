#!/usr/bin/env bash
# Builds the Debian packages cellguard, cellguard-robot and cellguard-hil from a Release build
# tree with CPack (packaging/CMakeLists.txt), then checks them (SR-16):
#   - dpkg-deb --info / --contents of each, kept beside the packages (*.info.txt, *.contents.txt);
#   - the files each package must ship, its conffiles and maintainer scripts;
#   - shared-library dependencies filled in by dpkg-shlibdeps (no empty Depends);
#   - no maintainer script enables or starts a service;
#   - lintian, with the tags this project accepts listed (and justified) in packaging/README.md.
# Usage: toolchain/package.sh [BUILD_DIR] [OUT_DIR]   (default build/ci, BUILD_DIR/packages)
# Exit 0 with the three .deb files in OUT_DIR, non-zero with the reason.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/ci}
out=$(realpath -m "${2:-$build/packages}")
jobs=${CELLGUARD_JOBS:-2}
fail() { echo "package.sh: $*" >&2; exit 1; }

[ -f "$build/CMakeCache.txt" ] || fail "$build is not a configured build tree (cmake --preset ci)"
grep -q '^CMAKE_BUILD_TYPE:STRING=Release' "$build/CMakeCache.txt" || fail "$build is not a Release build"
if grep -q '^CELLGUARD_SANITIZE:STRING=.\+' "$build/CMakeCache.txt"; then fail "$build is a sanitizer build"; fi
for tool in cpack dpkg-deb dpkg-shlibdeps lintian; do
  command -v "$tool" >/dev/null || fail "$tool not installed (toolchain/setup.sh)"
done

cmake --build "$build" -j "$jobs" --target cellguard cellguard-robot cellguard-hil cellguard-kinect-host >/dev/null
rm -rf "$out"
mkdir -p "$out"
(cd "$build" && cpack -G DEB -B "$out/cpack" >"$out/cpack.log" 2>&1) ||
  { cat "$out/cpack.log" >&2; fail "cpack failed"; }
mv "$out"/cpack/*.deb "$out"/
rm -rf "$out/cpack"

version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
arch=$(dpkg --print-architecture)
declare -A expect=(
  [cellguard]="./usr/bin/cellguard ./usr/bin/cellguard-kinect-host ./etc/cellguard/cell.yaml
    ./etc/cellguard/calibration/camera.yaml ./etc/cellguard/calibration/kinect.yaml
    ./lib/systemd/system/cellguard.service ./lib/systemd/system-generators/cellguard-generator
    ./usr/share/cellguard/tools/evidence_report.py ./usr/share/cellguard/tools/make-pki.sh ./usr/share/doc/cellguard/copyright
    ./usr/share/doc/cellguard/changelog.Debian.gz ./usr/share/doc/cellguard/README.md"
  [cellguard-robot]="./usr/bin/cellguard-robot ./lib/systemd/system/cellguard-robot.service
    ./usr/share/doc/cellguard-robot/copyright ./usr/share/doc/cellguard-robot/changelog.Debian.gz"
  [cellguard-hil]="./usr/bin/cellguard-hil ./usr/share/cellguard-hil/scenarios/01_tracking_hand_head.yaml
    ./usr/share/cellguard-hil/tools/plot_scenario.py ./usr/share/doc/cellguard-hil/copyright"
)
for pkg in cellguard cellguard-robot cellguard-hil; do
  deb="$out/${pkg}_${version}-1_${arch}.deb"
  [ -f "$deb" ] || fail "missing $deb (made: $(ls "$out"))"
  dpkg-deb --info "$deb" >"$out/$pkg.info.txt" || fail "dpkg-deb --info $deb"
  dpkg-deb --contents "$deb" >"$out/$pkg.contents.txt" || fail "dpkg-deb --contents $deb"
  [ "$(dpkg-deb -f "$deb" Package)" = "$pkg" ] || fail "$deb: Package is not $pkg"
  for f in ${expect[$pkg]}; do
    awk '{print $6}' "$out/$pkg.contents.txt" | grep -qxF "$f" || fail "$deb does not ship $f"
  done
  # Nothing but root-owned files (dpkg-deb --contents: owner/group is column 2).
  if awk '$2 != "root/root"' "$out/$pkg.contents.txt" | grep -q .; then fail "$deb ships files not owned by root"; fi
  depends=$(dpkg-deb -f "$deb" Depends)
  echo "$depends" | grep -q 'libc6' || fail "$deb: Depends lacks the shared-library dependencies (shlibdeps): $depends"
  ctl=$(mktemp -d)
  dpkg-deb --ctrl-tarfile "$deb" | tar -x -C "$ctl"
  for s in postinst prerm postrm; do
    [ -f "$ctl/$s" ] || continue
    sh -n "$ctl/$s" || fail "$deb: $s is not valid sh"
    if sed 's/#.*//' "$ctl/$s" | grep -Eq '(systemctl|deb-systemd-invoke|deb-systemd-helper).*\b(start|enable|restart|try-restart|unmask)\b'; then
      fail "$deb: $s enables or starts a service (a controller is never started on install)"
    fi
  done
  if [ "$pkg" = cellguard ]; then
    diff <(sort "$ctl/conffiles") <(printf '%s\n' /etc/cellguard/calibration/camera.yaml \
      /etc/cellguard/calibration/kinect.yaml /etc/cellguard/cell.yaml) >/dev/null ||
      fail "$deb: conffiles are not the cell file and its calibration: $(cat "$ctl/conffiles")"
    grep -q 'adduser --system' "$ctl/postinst" || fail "$deb: postinst does not create the cellguard user"
  fi
  rm -rf "$ctl"
  echo "package.sh: $deb ok ($(awk '{print $6}' "$out/$pkg.contents.txt" | grep -vc '/$') files; Depends: $depends)"
done

# lintian: the accepted tags and why are in packaging/README.md ("lintian"). Anything else at
# warning level or above fails.
accepted=$(sed -n 's/^| `\([a-z0-9-]*\)` | accepted.*/\1/p' packaging/README.md | paste -sd, -)
[ -n "$accepted" ] || fail "no accepted lintian tags found in packaging/README.md"
lintian --no-tag-display-limit --fail-on error,warning --suppress-tags "$accepted" "$out"/*.deb \
  >"$out/lintian.txt" 2>&1 || { cat "$out/lintian.txt" >&2; fail "lintian found problems (accepted: $accepted)"; }
echo "package.sh: lintian clean except the accepted tags ($accepted); $(grep -c . "$out/lintian.txt" || true) info lines in $out/lintian.txt"
echo "package.sh: packages in $out"
