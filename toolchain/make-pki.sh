#!/usr/bin/env bash
# make-pki.sh — the DDS Security credentials of one cellguard cell (OpenSSL only).
#
#   toolchain/make-pki.sh OUT_DIR [--cell NAME] [--days N] [--partition PATTERN] [--force]
#       Makes the whole PKI when OUT_DIR holds none; does nothing when it is complete; refuses
#       to touch a partial one (use --force to start over: every old credential is then void).
#   toolchain/make-pki.sh OUT_DIR --issue NAME --role ROLE [--not-before T] [--not-after T]
#       Issues (or renews: certificate rotation) one identity NAME with ROLE's permissions from
#       the CAs already in OUT_DIR: a second sensor node, a new monitor, a renewed certificate.
#       T is OpenSSL's YYYYMMDDHHMMSSZ (UTC); default: now .. now + --days.
#
# What it makes (drivers/dds/README.md, "Security"):
#   ca/identity_ca.key, ca/permissions_ca.key  the two CA private keys (0600): keep them OFF the
#                                              cell's machines; only this script needs them
#   identity_ca.pem                            trust anchor: signs every participant certificate
#   permissions_ca.pem                         trust anchor: signs governance and permissions
#   governance.p7s, governance_encrypt.p7s     the domain's rules, S/MIME signed (sign only /
#                                              sign + encrypt); link.security.governance picks one
#   <name>/identity.pem, <name>/identity_key.pem (0600), <name>/permissions.p7s
#                                              one identity per participant of the cell
# Roles and what they may do (topics with and without the ROS 2 "rt/" prefix):
#   controller   publishes velocity_override, safety_state, diagnostics (and the monitoring copies
#                of obstacles/skeletons); subscribes robot_state and the sensor streams
#   robot        publishes robot_state; subscribes velocity_override
#   camera-node  publishes obstacles           kinect-node  publishes skeletons
#   tracker      publishes external_skeletons  monitor      subscribes to everything, publishes only
#                                                           the clock probes (below)
#   hil-rig      the HIL rig's external tracker: publishes external_skeletons, subscribes to everything
#   every role   publishes and subscribes clock_probe, clock_echo (clock offset estimate, issue 13);
#                camera-node and kinect-node publish node_health, controller and monitor read it
set -euo pipefail

usage() { sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
die() { echo "make-pki.sh: $*" >&2; exit 1; }

[ $# -ge 1 ] || usage
case "$1" in -h|--help) usage ;; esac
out=$1; shift
cell=cellguard
days=3650
partition='*'
force=0
issue_name=""
issue_role=""
not_before=""
not_after=""
while [ $# -gt 0 ]; do
  case "$1" in
    --cell) cell=$2; shift 2 ;;
    --days) days=$2; shift 2 ;;
    --partition) partition=$2; shift 2 ;;
    --force) force=1; shift ;;
    --issue) issue_name=$2; shift 2 ;;
    --role) issue_role=$2; shift 2 ;;
    --not-before) not_before=$2; shift 2 ;;
    --not-after) not_after=$2; shift 2 ;;
    -h|--help) usage ;;
    *) die "unknown option $1 (see --help)" ;;
  esac
done
command -v openssl >/dev/null || die "openssl not found (Debian: apt-get install openssl)"
[[ "$days" =~ ^[0-9]+$ ]] || die "--days must be a whole number"
[[ "$cell" =~ ^[A-Za-z0-9._-]+$ ]] || die "--cell: letters, digits, . _ - only"

roles=(controller robot camera-node kinect-node tracker monitor hil-rig)
topic_names() {  # topic base names -> the XML <topic> list, native and ROS 2 names
  local t
  for t in "$@"; do printf '          <topic>cellguard/%s</topic><topic>rt/cellguard/%s</topic>\n' "$t" "$t"; done
}
all_topics=(velocity_override safety_state robot_state obstacles skeletons external_skeletons diagnostics
            node_health clock_probe clock_echo)
# Clock offset probes (issue 13): every process answers and sends them.
clock_topics="clock_probe clock_echo"

publishes() {
  case "$1" in
    controller) echo "velocity_override safety_state diagnostics obstacles skeletons $clock_topics" ;;
    robot) echo "robot_state $clock_topics" ;;
    camera-node) echo "obstacles node_health $clock_topics" ;;
    kinect-node) echo "skeletons node_health $clock_topics" ;;
    tracker|hil-rig) echo "external_skeletons $clock_topics" ;;
    monitor) echo "$clock_topics" ;;
    *) return 1 ;;
  esac
}
subscribes() {
  case "$1" in
    controller) echo "robot_state obstacles skeletons external_skeletons node_health $clock_topics" ;;
    robot) echo "velocity_override $clock_topics" ;;
    camera-node|kinect-node|tracker) echo "$clock_topics" ;;
    monitor|hil-rig) echo "${all_topics[*]}" ;;
    *) return 1 ;;
  esac
}

# The CA's issuing configuration (openssl ca: explicit validity dates, a record of every
# certificate issued in ca/index.txt).
write_ca_conf() {
  cat > "$out/ca/openssl.cnf" <<EOF
[ ca ]
default_ca = cellguard_identity_ca
[ cellguard_identity_ca ]
dir = $out/ca
database = \$dir/index.txt
serial = \$dir/serial
new_certs_dir = \$dir/issued
certificate = $out/identity_ca.pem
private_key = \$dir/identity_ca.key
default_md = sha256
policy = policy_any
unique_subject = no
copy_extensions = none
email_in_dn = no
x509_extensions = participant_ext
[ policy_any ]
organizationName = supplied
organizationalUnitName = supplied
commonName = supplied
[ participant_ext ]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid
EOF
}

subject_of() { echo "/O=cellguard/OU=$cell/CN=$1"; }
# The subject as the permissions document names it (RFC 4514 order, as OpenSSL prints it).
subject_dn() { echo "CN=$1,OU=$cell,O=cellguard"; }

sign_smime() {  # xml -> p7s, signed by the permissions CA
  openssl smime -sign -text -in "$1" -out "$2" -signer "$out/permissions_ca.pem" \
    -inkey "$out/ca/permissions_ca.key" -md sha256
}

iso_utc() {  # OpenSSL time (YYYYMMDDHHMMSSZ) -> xsd:dateTime for the permissions validity
  local t=$1
  echo "${t:0:4}-${t:4:2}-${t:6:2}T${t:8:2}:${t:10:2}:${t:12:2}"
}

write_permissions() {  # name role not_before not_after (OpenSSL times)
  local name=$1 role=$2 nb=$3 na=$4 pub sub
  pub=$(publishes "$role") || die "unknown role '$role' (one of: ${roles[*]})"
  sub=$(subscribes "$role")
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- cellguard cell '$cell': permissions of '$name' (role $role). Generated by make-pki.sh. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>$(subject_dn "$name")</subject_name>
      <validity>
        <not_before>$(iso_utc "$nb")</not_before>
        <not_after>$(iso_utc "$na")</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
EOF
    if [ -n "$pub" ]; then
      # shellcheck disable=SC2086
      printf '        <publish>\n          <topics>\n%s\n          </topics>\n          <partitions><partition>%s</partition></partitions>\n        </publish>\n' \
        "$(topic_names $pub)" "$partition"
    fi
    if [ -n "$sub" ]; then
      # shellcheck disable=SC2086
      printf '        <subscribe>\n          <topics>\n%s\n          </topics>\n          <partitions><partition>%s</partition></partitions>\n        </subscribe>\n' \
        "$(topic_names $sub)" "$partition"
    fi
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } > "$out/$name/permissions.xml"
  sign_smime "$out/$name/permissions.xml" "$out/$name/permissions.p7s"
}

issue() {  # name role [not_before not_after]
  local name=$1 role=$2 nb=${3:-} na=${4:-}
  [[ "$name" =~ ^[A-Za-z0-9._-]+$ ]] || die "identity name: letters, digits, . _ - only"
  publishes "$role" >/dev/null || die "unknown role '$role' (one of: ${roles[*]})"
  [ -n "$nb" ] || nb=$(date -u +%Y%m%d%H%M%SZ)
  [ -n "$na" ] || na=$(date -u -d "+$days days" +%Y%m%d%H%M%SZ)
  mkdir -p "$out/$name"
  local key=$out/$name/identity_key.pem
  (umask 077; openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$key.new" 2>/dev/null)
  openssl req -new -key "$key.new" -subj "$(subject_of "$name")" -out "$out/$name/identity.csr"
  openssl ca -batch -notext -config "$out/ca/openssl.cnf" -startdate "$nb" -enddate "$na" \
    -in "$out/$name/identity.csr" -out "$out/$name/identity.pem.new" 2>/dev/null \
    || die "the identity CA refused to issue '$name' (dates $nb .. $na?)"
  mv "$key.new" "$key"
  mv "$out/$name/identity.pem.new" "$out/$name/identity.pem"
  rm -f "$out/$name/identity.csr"
  write_permissions "$name" "$role" "$nb" "$na"
  echo "$role" > "$out/$name/role"
}

write_governance() {  # file, data protection kind (SIGN | ENCRYPT)
  local kind=$1 file=$2 meta
  # Submessage (metadata) protection with origin authentication: a reader of a topic (e.g. a
  # monitor of the override) holds the writer's key, and could forge its samples to other
  # readers if the MAC were shared; receiver-specific MACs prevent that.
  meta="${kind}_WITH_ORIGIN_AUTHENTICATION"
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- cellguard cell '$cell': domain governance ($kind). Generated by make-pki.sh. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>$kind</discovery_protection_kind>
      <liveliness_protection_kind>$kind</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
EOF
    local t
    for t in "${all_topics[@]}" '*'; do
      local expr
      if [ "$t" = '*' ]; then expr='*'; else expr="*cellguard/$t"; fi
      cat <<EOF
        <topic_rule>
          <topic_expression>$expr</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$meta</metadata_protection_kind>
          <data_protection_kind>$kind</data_protection_kind>
        </topic_rule>
EOF
    done
    cat <<EOF
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  } > "$file"
}

complete() {
  local f
  for f in identity_ca.pem permissions_ca.pem governance.p7s governance_encrypt.p7s ca/identity_ca.key \
           ca/permissions_ca.key ca/openssl.cnf; do
    [ -s "$out/$f" ] || return 1
  done
  for f in "${roles[@]}"; do
    [ -s "$out/$f/identity.pem" ] && [ -s "$out/$f/identity_key.pem" ] && [ -s "$out/$f/permissions.p7s" ] || return 1
  done
}

# ---- issue one identity from an existing PKI -------------------------------------------------
if [ -n "$issue_name" ]; then
  [ -n "$issue_role" ] || die "--issue needs --role (one of: ${roles[*]})"
  out=$(cd "$out" 2>/dev/null && pwd) || die "$1: no PKI there (make it first: make-pki.sh OUT_DIR)"
  [ -s "$out/ca/identity_ca.key" ] && [ -s "$out/ca/openssl.cnf" ] || die "$out: no CA keys (ca/) to issue with"
  [ -s "$out/ca/cell" ] && cell=$(cat "$out/ca/cell")
  [ -s "$out/ca/partition" ] && partition=$(cat "$out/ca/partition")
  issue "$issue_name" "$issue_role" "$not_before" "$not_after"
  echo "make-pki.sh: issued '$issue_name' (role $issue_role) in $out"
  exit 0
fi

# ---- the whole PKI ---------------------------------------------------------------------------
mkdir -p "$out"
out=$(cd "$out" && pwd)
# One maker at a time (the README's two commands and the tests may call this at once).
exec 9<"$(dirname "$out")"
flock 9
if complete && [ $force -eq 0 ]; then
  echo "make-pki.sh: $out already holds a complete PKI (nothing done; --force to replace it)"
  exit 0
fi
if [ $force -eq 0 ] && [ -n "$(ls -A "$out")" ]; then
  die "$out holds an incomplete PKI; refusing to overwrite it (--force replaces every credential)"
fi
rm -rf "${out:?}/ca" "$out/identity_ca.pem" "$out/permissions_ca.pem" "$out"/governance*.p7s "$out"/governance*.xml
for r in "${roles[@]}"; do rm -rf "${out:?}/$r"; done
mkdir -p "$out/ca/issued"
chmod 700 "$out/ca"
: > "$out/ca/index.txt"
openssl rand -hex 16 > "$out/ca/serial"
echo "$cell" > "$out/ca/cell"
echo "$partition" > "$out/ca/partition"
write_ca_conf
(umask 077
 openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$out/ca/identity_ca.key" 2>/dev/null
 openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$out/ca/permissions_ca.key" 2>/dev/null)
ca_ext=(-addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature")
openssl req -x509 -new -sha256 -days "$days" -key "$out/ca/identity_ca.key" \
  -subj "/O=cellguard/OU=$cell/CN=$cell identity CA" "${ca_ext[@]}" -out "$out/identity_ca.pem"
openssl req -x509 -new -sha256 -days "$days" -key "$out/ca/permissions_ca.key" \
  -subj "/O=cellguard/OU=$cell/CN=$cell permissions CA" "${ca_ext[@]}" -out "$out/permissions_ca.pem"
write_governance SIGN "$out/governance.xml"
write_governance ENCRYPT "$out/governance_encrypt.xml"
sign_smime "$out/governance.xml" "$out/governance.p7s"
sign_smime "$out/governance_encrypt.xml" "$out/governance_encrypt.p7s"
for r in "${roles[@]}"; do issue "$r" "$r"; done
complete || die "internal: the PKI in $out is incomplete"
echo "make-pki.sh: made the PKI of cell '$cell' in $out (${#roles[@]} identities; CA keys in $out/ca: keep them off the cell)"
