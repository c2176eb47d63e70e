#!/usr/bin/env bash
# The deployment test (SR-16, SR-02; issue 14): the Debian packages on a fresh Debian 12 host.
#   1. a Debian 12 root made by mmdebstrap (systemd + the packages' run-time dependencies), cached
#      under /tmp keyed by its package list and apt sources (a re-run reuses it);
#   2. boot it with systemd as PID 1 (systemd-nspawn --boot, on an overlay of the cached root, the
#      host's network namespace so DDS on loopback reaches the host);
#   3. apt-get install the three .deb files inside; the user exists, nothing was enabled or started;
#   4. the integrator's step: a cell file in /etc/cellguard with loop.cpu 1 and its DDS Security
#      credentials in /etc/cellguard/security (made by toolchain/make-pki.sh on the host; the
#      host's monitor has its own identity), daemon-reload (the generator writes CPUAffinity=0
#      for both units); start cellguard-robot and cellguard;
#      both active as user cellguard with LimitRTPRIO/LimitMEMLOCK, the watchdog pinged;
#   5. from the host, over DDS (`cellguard monitor` of the build tree): the controller publishes its
#      safety state and the robot its state; the journal has the protective stop at start-up with
#      its structured reason fields;
#   6. `systemctl stop cellguard`: no safety state any more and the robot interface, still running,
#      holds the robot in its own protective stop (robot_stopped, speed 0), seen from the host;
#   7. apt-get purge: no cellguard process, unit, file or directory is left; the container is
#      powered off and the host has nothing of it left running.
# Fails loudly (exit 1, with the step) where it cannot run: not root, no systemd-nspawn, no
# mmdebstrap, no packages. Every wait is bounded.
# Usage: tests/deploy/nspawn_test.sh BUILD_DIR [PACKAGE_DIR]   (packages: toolchain/package.sh)
set -euo pipefail
build=$(realpath "${1:?usage: nspawn_test.sh BUILD_DIR [PACKAGE_DIR]}")
debs=$(realpath "${2:-$build/packages}")
cellguard="$build/apps/cellguard"
t0=$(date +%s)
step() { printf '[%4ds] %s\n' $(($(date +%s) - t0)) "$*"; }
fail() { printf '[%4ds] FAIL: %s\n' $(($(date +%s) - t0)) "$*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || fail "must run as root (systemd-nspawn, mmdebstrap, overlay mounts)"
for tool in systemd-nspawn mmdebstrap nsenter mount sha256sum; do
  command -v "$tool" >/dev/null || fail "$tool not installed (toolchain/setup.sh installs systemd-container, mmdebstrap)"
done
[ -x "$cellguard" ] || fail "$cellguard not built"
shopt -s nullglob
pkgs=("$debs"/cellguard_*.deb "$debs"/cellguard-robot_*.deb "$debs"/cellguard-hil_*.deb)
[ ${#pkgs[@]} -eq 3 ] || fail "expected the three packages in $debs (toolchain/package.sh $build), found ${#pkgs[@]}"

# ---- 1. the cached root ----------------------------------------------------------------------
# Its package list: systemd and what the packages depend on (names only), so that installing the
# packages needs no network; keyed with the host's apt sources (what mmdebstrap uses).
deps=$(for d in "${pkgs[@]}"; do dpkg-deb -f "$d" Depends; done | tr ',' '\n' | sed 's/|.*//; s/(.*)//; s/ //g' |
  grep -v '^cellguard' | grep -v '^$' | sort -u)
base="systemd systemd-sysv dbus procps"
list=$(printf '%s\n' $base $deps | sort -u | paste -sd, -)
sources=()
for s in /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
  [ -s "$s" ] && sources+=("$s")
done
[ ${#sources[@]} -gt 0 ] || fail "no apt sources on this host to build the root from"
key=$( (echo "bookworm $list"; cat "${sources[@]}") | sha256sum | cut -c1-16)
cache=/tmp/cellguard-deploy-cache
root="$cache/root-$key"
mkdir -p "$cache"
exec 9>"$cache/lock"
flock -w 900 9 || fail "another deployment test holds $cache/lock"
if [ ! -f "$root/.complete" ]; then
  step "building the Debian 12 root (mmdebstrap, cold: not cached yet) with: $list"
  rm -rf "$root" "$root.tmp"
  timeout 900 mmdebstrap --variant=minbase --include="$list" --skip=cleanup/apt/lists \
    bookworm "$root.tmp" "${sources[@]}" >"$cache/mmdebstrap-$key.log" 2>&1 ||
    { tail -30 "$cache/mmdebstrap-$key.log" >&2; fail "mmdebstrap failed (log: $cache/mmdebstrap-$key.log)"; }
  # No getty on a console-less container; no network management needed (host network).
  rm -f "$root.tmp/etc/systemd/system/getty.target.wants/"* 2>/dev/null || true
  echo "cellguard-deploy" >"$root.tmp/etc/hostname"
  touch "$root.tmp/.complete"
  mv "$root.tmp" "$root"
  # Keep only this root: older keys are stale package lists.
  for old in "$cache"/root-*; do [ "$old" = "$root" ] || rm -rf "$old"; done
  step "root cached as $root"
else
  step "cached root $root"
fi
flock -u 9

# ---- 2. boot it on an overlay ----------------------------------------------------------------
# Can systemd raise hard limits here? Not in a sandbox whose bounding set lacks CAP_SYS_RESOURCE.
capbnd=$(awk '/^CapBnd:/ {print $2}' /proc/self/status)
if (( (16#$capbnd >> 24) & 1 )); then can_raise_limits=yes; else can_raise_limits=no; fi
work=$(mktemp -d /tmp/cellguard-deploy-run.XXXXXX)
machine="cgdeploy$$"
nspawn_pid=""
cpid=""
cleanup() {
  set +e
  if [ -n "$nspawn_pid" ] && kill -0 "$nspawn_pid" 2>/dev/null; then
    [ -n "$cpid" ] && nsenter -t "$cpid" -a systemctl poweroff --no-block >/dev/null 2>&1
    for _ in $(seq 1 150); do kill -0 "$nspawn_pid" 2>/dev/null || break; sleep 0.2; done
    kill -TERM "$nspawn_pid" 2>/dev/null
    for _ in $(seq 1 50); do kill -0 "$nspawn_pid" 2>/dev/null || break; sleep 0.2; done
    kill -KILL "$nspawn_pid" 2>/dev/null
    wait "$nspawn_pid" 2>/dev/null
  fi
  mountpoint -q "$work/merged" && umount -l "$work/merged"
  rm -rf "$work"
}
trap cleanup EXIT
mkdir -p "$work"/{upper,ovl,merged}
if ! mount -t overlay overlay -o "lowerdir=$root,upperdir=$work/upper,workdir=$work/ovl" "$work/merged" 2>/dev/null; then
  step "overlayfs not available: copying the root"
  cp -a "$root/." "$work/merged/"
fi
mkdir -p "$work/merged/root/debs"
cp "${pkgs[@]}" "$work/merged/root/debs/"
step "booting the root: systemd-nspawn --boot --register=no --keep-unit (machine $machine)"
# systemd on a real host holds every capability; nspawn's default set lacks the ones the units'
# LimitRTPRIO=/LimitMEMLOCK= (raising hard limits) and the loop's SCHED_FIFO/mlockall need.
systemd-nspawn --register=no --keep-unit --boot --console=read-only -D "$work/merged" -M "$machine" \
  --capability=CAP_SYS_RESOURCE,CAP_SYS_NICE,CAP_IPC_LOCK \
  >"$work/boot.log" 2>&1 &
nspawn_pid=$!
# The container's PID 1 (systemd) is a descendant of nspawn. Not any descendant named systemd:
# the children PID 1 forks for its services carry its name until they exec, so a pick by name can
# land on one that is gone a moment later (a CI run did: every systemctl then failed, state '').
# The one whose innermost PID (NSpid's last field) is 1 is the container's init.
container_init() {
  local x
  for x in $(ps -e -o pid=,ppid=,comm= | awk -v p="$nspawn_pid" '
    { par[$1] = $2; comm[$1] = $3 }
    END { for (x in par) if (comm[x] == "systemd") { y = x; while (y in par && y != p) y = par[y]; if (y == p) print x } }'); do
    [ "$(awk '/^NSpid:/ {print $NF}' "/proc/$x/status" 2>/dev/null)" = 1 ] && { echo "$x"; return 0; }
  done
  return 0
}
for _ in $(seq 1 150); do
  cpid=$(container_init)
  [ -n "$cpid" ] && break
  kill -0 "$nspawn_pid" 2>/dev/null || { cat "$work/boot.log" >&2; fail "systemd-nspawn exited"; }
  sleep 0.2
done
[ -n "$cpid" ] || fail "no systemd (PID 1 of its namespace) inside the container after 30 s"
ct() { nsenter -t "$cpid" -a "$@"; }
state=""
for _ in $(seq 1 300); do
  state=$(ct systemctl is-system-running 2>"$work/systemctl.err" || true)
  case "$state" in running | degraded) break ;; esac
  kill -0 "$cpid" 2>/dev/null || fail "the container's systemd (host PID $cpid) is gone"
  sleep 0.2
done
case "$state" in running | degraded) ;; *) tail -20 "$work/boot.log" >&2
  fail "container did not boot (state '$state', systemctl said: $(tr '\n' ' ' <"$work/systemctl.err"))" ;;
esac
step "container booted (systemd PID $cpid on the host, state $state)"

# ---- 3. install ------------------------------------------------------------------------------
inside=()
for p in "${pkgs[@]}"; do inside+=("/root/debs/$(basename "$p")"); done
ct env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${inside[@]}" \
  >"$work/apt-install.log" 2>&1 || { cat "$work/apt-install.log" >&2; fail "apt-get install of the packages failed"; }
grep -q "Setting up cellguard " "$work/apt-install.log" || { cat "$work/apt-install.log" >&2; fail "apt did not set up cellguard"; }
ct getent passwd cellguard >/dev/null || fail "the cellguard user was not created"
for u in cellguard cellguard-robot; do
  a=$(ct systemctl is-active "$u.service" || true)
  e=$(ct systemctl is-enabled "$u.service" || true)
  [ "$a" = inactive ] || fail "$u.service is '$a' after install: a controller must never start on install"
  [ "$e" = disabled ] || fail "$u.service is '$e' after install: it must not be enabled on install"
done
[ "$(ct stat -c '%a %U:%G' /etc/cellguard/security)" = "750 root:cellguard" ] || fail "/etc/cellguard/security mode"
ct cellguard check-config --role none /etc/cellguard/cell.yaml >/dev/null || fail "the shipped /etc/cellguard/cell.yaml is invalid"
# Secure by default (SR-13): without the cell's credentials the controller refuses to start and
# names the command that makes them.
if ct cellguard check-config --role controller /etc/cellguard/cell.yaml >"$work/no-credentials.txt" 2>&1; then
  fail "the shipped cell passed without credentials"
fi
grep -q "make-pki.sh /etc/cellguard/security" "$work/no-credentials.txt" ||
  { cat "$work/no-credentials.txt" >&2; fail "missing credentials: the command that makes them is not named"; }
step "installed: user cellguard, both services inactive and disabled, shipped cell valid (credentials refused until made)"

# ---- 4. configure and start ------------------------------------------------------------------
partition="deploy-$$-$(date +%s)"
dds='<General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery>'
link="link:
  partition: $partition
  dds_config: '$dds'"
# The shipped cell with the integrator's changes: loop CPU 1 (this VM: 2 CPUs), this DDS network.
sed -e 's/^  cpu: -1 .*/  cpu: 1/' -e '/^link:/,$d' "$work/merged/etc/cellguard/cell.yaml" >"$work/cell.yaml"
printf '%s\n' "$link" >>"$work/cell.yaml"
sed -n '/^robot_interface:/,$p' "$work/merged/etc/cellguard/cell.yaml" >>"$work/cell.yaml"
grep -q '^  cpu: 1$' "$work/cell.yaml" || fail "could not set loop.cpu in the test cell"
ct cp /dev/stdin /etc/cellguard/cell.yaml <"$work/cell.yaml"
# The integrator's credentials (SR-13): the cell's PKI made on a trusted machine (here: the host,
# pinned to this cell's partition); the controller's and the robot's files into
# /etc/cellguard/security (keys 0640 root:cellguard), the monitor's stay on the host.
src=$(cd "$(dirname "$0")/../.." && pwd)
"$src/toolchain/make-pki.sh" "$work/security" --cell deploy --partition "$partition" >/dev/null || fail "make-pki.sh failed"
sec="$work/merged/etc/cellguard/security"
cp "$work/security/identity_ca.pem" "$work/security/permissions_ca.pem" "$work/security/governance.p7s" "$sec/"
for r in controller robot; do
  mkdir -p "$sec/$r"
  cp "$work/security/$r/identity.pem" "$work/security/$r/identity_key.pem" "$work/security/$r/permissions.p7s" "$sec/$r/"
done
ct chown -R root:cellguard /etc/cellguard/security
ct find /etc/cellguard/security -name identity_key.pem -exec chmod 0640 {} +
ct cellguard check-config /etc/cellguard/cell.yaml >/dev/null || fail "the test cell or its credentials are invalid"
printf 'cell: {name: deploy-monitor}\ncamera: {enabled: false}\nkinect: {enabled: false}\nwatchdog: {camera: {required: false}, kinect: {required: false}}\n%s\n' "$link" >"$work/host.yaml"
ct systemctl daemon-reload
for u in cellguard cellguard-robot; do
  aff=$(ct systemctl show -p CPUAffinity --value "$u.service")
  [ "$aff" = 0 ] || fail "$u.service CPUAffinity is '$aff', expected 0 (the generator, from loop.cpu 1)"
done
step "generator: CPUAffinity=0 for both units (loop.cpu 1)"
ct systemctl start cellguard-robot.service || { ct journalctl -u cellguard-robot --no-pager | tail -20 >&2; fail "cellguard-robot did not start"; }
ct systemctl start cellguard.service || { ct journalctl -u cellguard --no-pager | tail -30 >&2; fail "cellguard did not start"; }
for u in cellguard cellguard-robot; do
  [ "$(ct systemctl is-active "$u.service")" = active ] || fail "$u.service not active"
  pid=$(ct systemctl show -p MainPID --value "$u.service")
  [ "$(ct ps -o user= -p "$pid" | tr -d ' ')" = cellguard ] || fail "$u runs as $(ct ps -o user= -p "$pid")"
  [ "$(ct systemctl show -p LimitRTPRIO --value "$u.service")" = 95 ] || fail "$u.service: LimitRTPRIO is not 95"
  [ "$(ct systemctl show -p LimitMEMLOCK --value "$u.service")" = infinity ] || fail "$u.service: LimitMEMLOCK is not infinity"
  ct cat "/proc/$pid/limits" >"$work/limits-$u.txt"
  if [ "$can_raise_limits" = yes ]; then
    grep -Eq 'Max realtime priority +95 +95' "$work/limits-$u.txt" || { cat "$work/limits-$u.txt" >&2; fail "$u: LimitRTPRIO not applied"; }
    grep -Eq 'Max locked memory +unlimited +unlimited' "$work/limits-$u.txt" || { cat "$work/limits-$u.txt" >&2; fail "$u: LimitMEMLOCK not applied"; }
  fi
done
if [ "$can_raise_limits" = yes ]; then
  step "both services active as user cellguard; the processes run with rtprio 95, memlock unlimited"
else
  step "both services active as user cellguard; LimitRTPRIO=95 / LimitMEMLOCK=infinity configured in systemd"
  step "WARNING: NOT VERIFIED here: this host's capability bounding set lacks CAP_SYS_RESOURCE (a sandbox), so no process on it can raise a hard limit and the services run with the host's ceilings (rtprio $(ulimit -Hr), memlock $(ulimit -Hl) KiB); on a host whose systemd holds CAP_SYS_RESOURCE the test checks the processes' limits too"
fi

# ---- 5. from the host over DDS -----------------------------------------------------------------
timeout 30 "$cellguard" monitor --config "$work/host.yaml" --duration-s 5 --interval-ms 1000 >"$work/monitor-running.jsonl" ||
  fail "cellguard monitor failed on the host"
tail -n 2 "$work/monitor-running.jsonl" | python3 -c '
import json, sys
rows = [json.loads(l) for l in sys.stdin]
for r in rows:
    assert r["safety_states"] >= 100, "controller publishes no safety state over DDS (%s)" % r
    assert r["robot_states"] >= 100, "robot interface publishes no robot state over DDS (%s)" % r
    assert r["mode"] is not None
' || { cat "$work/monitor-running.jsonl" >&2; fail "the host does not see both services over DDS"; }
step "host sees over DDS: $(tail -n 1 "$work/monitor-running.jsonl")"
wd=$(ct systemctl show -p WatchdogTimestampMonotonic --value cellguard.service)
[ "${wd:-0}" -gt 0 ] || fail "cellguard.service watchdog never pinged (WatchdogTimestampMonotonic=$wd)"
ct journalctl -u cellguard.service -o json --no-pager CELLGUARD_EVENT=protective_stop >"$work/journal-stops.jsonl" || true
python3 -c '
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
assert rows, "no protective_stop entry with structured fields in the journal"
r = rows[0]
for k in ("CELLGUARD_MODE", "CELLGUARD_REASONS", "CELLGUARD_REASON_BITS", "CELLGUARD_TICK"):
    assert k in r, "journal entry lacks " + k
assert r["CELLGUARD_MODE"] == "protective_stop"
' "$work/journal-stops.jsonl" || fail "journal: stop reasons are not structured fields"
step "watchdog pinged by the loop heartbeat; journal: $(wc -l <"$work/journal-stops.jsonl") protective_stop entries with reason fields"

# ---- 6. stop the controller: the robot interface stops the robot ------------------------------
ct systemctl stop cellguard.service
[ "$(ct systemctl is-active cellguard-robot.service)" = active ] || fail "cellguard-robot stopped with the controller"
timeout 30 "$cellguard" monitor --config "$work/host.yaml" --duration-s 4 --interval-ms 1000 >"$work/monitor-stopped.jsonl" ||
  fail "cellguard monitor failed on the host"
tail -n 2 "$work/monitor-stopped.jsonl" | python3 -c '
import json, sys
rows = [json.loads(l) for l in sys.stdin]
for r in rows:
    assert r["safety_states"] == 0, "safety state still published after the controller stopped (%s)" % r
    assert r["robot_states"] >= 100, "robot interface no longer publishes (%s)" % r
    assert r["robot_stopped"] is True, "robot not in its protective stop (%s)" % r
    assert r["robot_speed_mps"] < 1e-6, "robot still moving (%s)" % r
' || { cat "$work/monitor-stopped.jsonl" >&2; fail "the robot interface did not stop the robot"; }
ct journalctl -u cellguard-robot.service --no-pager -o cat | grep -q '"event": "protective_stop"' ||
  fail "no protective_stop event of the robot interface in its journal"
step "controller stopped: no safety state; robot interface holds the robot stopped ($(tail -n 1 "$work/monitor-stopped.jsonl"))"

# ---- 7. purge: nothing left ----------------------------------------------------------------------
ct env DEBIAN_FRONTEND=noninteractive apt-get purge -y -q cellguard-hil cellguard-robot cellguard >"$work/apt-purge.log" 2>&1 ||
  { cat "$work/apt-purge.log" >&2; fail "apt-get purge failed"; }
left=$(ct ps -e -o user=,comm= | awk '$1 == "cellguard" || $2 ~ /^cellguard/' || true)
[ -z "$left" ] || fail "processes left after purge: $left"
for u in cellguard cellguard-robot; do
  st=$(ct systemctl show -p LoadState --value "$u.service")
  [ "$st" = not-found ] || fail "$u.service still known to systemd after purge (LoadState=$st)"
done
# The site's credentials (provisioned in step 4, not package files) are kept on purge, and purge
# says so (postrm: keys are never deleted silently); nothing else may stay. The operator removes them.
if ct test -d /etc/cellguard/security; then
  grep -q "/etc/cellguard/security is not empty: kept" "$work/apt-purge.log" ||
    fail "purge kept /etc/cellguard/security without saying so"
  extra=$(ct find /etc/cellguard -mindepth 1 -not -path '/etc/cellguard/security' -not -path '/etc/cellguard/security/*')
  [ -z "$extra" ] || fail "left in /etc/cellguard after purge besides the credentials: $extra"
  ct rm -rf /etc/cellguard
  step "purge kept only the provisioned credentials, and said so; removed as an operator would"
fi
for p in /etc/cellguard /var/lib/cellguard /var/lib/cellguard-robot /usr/bin/cellguard /lib/systemd/system/cellguard.service \
  /lib/systemd/system-generators/cellguard-generator /run/systemd/generator/cellguard.service.d; do
  if ct test -e "$p"; then fail "$p left after purge"; fi
done
step "purged: no process, unit or file left"
ct systemctl poweroff --no-block >/dev/null 2>&1 || true
for _ in $(seq 1 150); do kill -0 "$nspawn_pid" 2>/dev/null || break; sleep 0.2; done
kill -0 "$nspawn_pid" 2>/dev/null && fail "the container did not power off within 30 s"
wait "$nspawn_pid" 2>/dev/null || true
if ps -e -o pid=,args= | grep -v grep | grep -q -- "$work/merged"; then fail "something of the container still runs"; fi
nspawn_pid=""
step "container powered off; nothing left running. PASS ($(($(date +%s) - t0)) s)"
