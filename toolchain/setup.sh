#!/usr/bin/env bash
# Installs every Debian 12 package cellguard needs to build, test, benchmark and plot.
# Idempotent: packages already present are left alone; safe to run on every invocation.
# Runs as root (CI, fresh machine) or through sudo when available.
set -euo pipefail

packages=(
  # compilers and build
  build-essential g++ cmake ninja-build pkg-config git ca-certificates
  clang clang-tidy clang-format libclang-rt-14-dev
  g++-aarch64-linux-gnu
  # libraries
  libeigen3-dev libopencv-dev
  gstreamer1.0-plugins-base  # videotestsrc + appsink: the camera driver's GStreamer source test
  libfreenect-dev libfreenect-bin
  cyclonedds-dev cyclonedds-tools
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libboost-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  # network tests (tests/net): namespaces, bridge and veth (iproute2), loss and partitions
  # (nftables), the userspace impairment stage (iptables NFQUEUE, libnetfilter-queue), unshare
  iproute2 nftables iptables libnetfilter-queue-dev util-linux
  # evidence, plots, analysis
  python3 python3-matplotlib python3-numpy valgrind procps psmisc
  # deployment (issue 14): sd_notify/journald, Debian packages and their checks, the nspawn
  # deployment test (a Debian 12 root booted with systemd), the host audit's cyclictest
  libsystemd-dev dpkg-dev fakeroot lintian mmdebstrap systemd-container util-linux rt-tests
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "toolchain/setup.sh: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "toolchain/setup.sh: missing packages (${missing[*]}) and not root; install them as root" >&2
    exit 1
  fi
fi

echo "toolchain/setup.sh: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "toolchain/setup.sh: done"
