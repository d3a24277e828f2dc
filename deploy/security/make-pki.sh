#!/usr/bin/env bash
# make-pki.sh: the DDS-Security files of fjm-ailc (OMG DDS-Security 1.1: PKI-DH authentication,
# Access-Permissions, AES-GCM-GMAC), made with openssl.
#
#   make-pki.sh OUTDIR [--days N] [--rotate] [--viewer NAME]... [--rtps-protection KIND]
#               [--metadata-protection KIND] [--payload-protection KIND]
#
#   --days N       validity of the role certificates and permissions (default 365); the two CAs
#                  are valid for max(N, 3650) days
#   --rotate       new keys and certificates for every role (the CAs are kept, so peers that
#                  still hold the old certificates keep authenticating until restarted);
#                  without it a second run keeps every existing key and certificate
#   --viewer NAME  also an identity NAME with the viewer's permissions (read-only monitoring:
#                  subscribe fjm/tracking_error and fjm/iteration_summary, nothing else); may be
#                  repeated; a later run without it keeps that identity (the name gets a
#                  suffix "-N" when needed for Cyclone DDS, see deploy/docs/security.md)
#   --rtps-protection KIND      NONE (default), SIGN or ENCRYPT: every RTPS message
#   --metadata-protection KIND  NONE (default), SIGN or ENCRYPT: the submessages (DATA headers,
#                  HEARTBEAT, ACKNACK, GAP) of the command, state, learning and resume topics
#                  (the monitoring topics' are always signed: Cyclone DDS 0.10 reads nothing of
#                  them otherwise)
#   --payload-protection KIND   NONE, SIGN or ENCRYPT (default): the payload of those topics.
#                  The default encrypts (AES-GCM: also authenticates) every payload of them and
#                  signs the monitoring payloads, at 1.2x the unsecured lockstep tick;
#                  --rtps-protection SIGN --metadata-protection ENCRYPT adds integrity of the
#                  RTPS messages and submessages against someone on the network (2-3x):
#                  deploy/docs/security.md section 5

# OUTDIR afterwards (one directory per identity, mounted read-only into its service):
#   ca/                          identity_ca.{cert,key}.pem, permissions_ca.{cert,key}.pem:
#                                the CA keys, never given to a service
#   plant/ controller/ memory/ viewer/ [NAME/]
#       identity_ca.cert.pem     the identity CA (authenticates peers)
#       permissions_ca.cert.pem  the permissions CA (checks governance and permissions)
#       cert.pem key.pem         this identity (ECDSA P-256, subject CN=fjm-ROLE or CN=NAME;
#                                key.pem mode 0600)
#       governance.p7s           governance.xml signed (S/MIME) by the permissions CA
#       permissions.p7s          this identity's permissions.xml, signed the same way
#       governance.xml permissions.xml   the unsigned sources (for reading)
#
# Idempotent: files that exist are kept (keys, certificates); the governance and permissions are
# re-signed only when their XML changed or a certificate was renewed. Services take
# --security OUTDIR (their own identity directory OUTDIR/ROLE is picked by the executable) or
# --security OUTDIR/ROLE. deploy/docs/security.md explains the choices.
set -euo pipefail
umask 077

usage() { sed -n '2,27p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
die() { echo "make-pki.sh: $*" >&2; exit 1; }

out=""
days=365
rotate=0
viewers=()
rtps_protection=NONE
payload_protection=ENCRYPT
metadata_protection=NONE
while [ $# -gt 0 ]; do
  case "$1" in
    --days) [ $# -ge 2 ] || usage; days=$2; shift 2 ;;
    --rotate) rotate=1; shift ;;
    --viewer) [ $# -ge 2 ] || usage; viewers+=("$2"); shift 2 ;;
    --rtps-protection) [ $# -ge 2 ] || usage; rtps_protection=$2; shift 2 ;;
    --payload-protection) [ $# -ge 2 ] || usage; payload_protection=$2; shift 2 ;;
    --metadata-protection) [ $# -ge 2 ] || usage; metadata_protection=$2; shift 2 ;;
    -h|--help) usage ;;
    -*) echo "make-pki.sh: unknown option $1" >&2; usage ;;
    *) [ -z "$out" ] || usage; out=$1; shift ;;
  esac
done
[ -n "$out" ] || usage
[[ "$days" =~ ^[1-9][0-9]*$ ]] || die "--days must be a positive integer, not '$days'"
for k in "$rtps_protection" "$payload_protection" "$metadata_protection"; do
  case "$k" in NONE|SIGN|ENCRYPT) ;; *) die "protection kind must be NONE, SIGN or ENCRYPT, not '$k'" ;; esac
done
for v in "${viewers[@]}"; do
  [[ "$v" =~ ^[A-Za-z0-9][A-Za-z0-9_.-]*$ ]] || die "--viewer NAME: letters, digits, '_', '.', '-' only, not '$v'"
  case "$v" in ca|plant|controller|memory) die "--viewer $v: that name is taken" ;; esac
done
command -v openssl >/dev/null || die "openssl not found (Debian: apt-get install openssl)"

mkdir -p "$out/ca"
chmod 0755 "$out"
chmod 0700 "$out/ca"
ca_days=$(( days > 3650 ? days : 3650 ))

# Leaf certificates are signed with 'openssl ca', which takes explicit start and end dates.
# FJM_PKI_STARTDATE / FJM_PKI_ENDDATE (YYYYMMDDHHMMSSZ) override them: the tests make expired and
# not-yet-valid certificates that way.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

now_utc() { date -u +%Y%m%d%H%M%SZ; }
plus_days_utc() { date -u -d "+$1 days" +%Y%m%d%H%M%SZ; }
# XML dateTime for the permissions' validity
xml_date() { date -u -d "$1" +%Y-%m-%dT%H:%M:%S; }

make_ca() {  # NAME CN
  local name=$1 cn=$2
  local key="$out/ca/$name.key.pem" cert="$out/ca/$name.cert.pem"
  if [ -s "$key" ] && [ -s "$cert" ]; then return; fi
  openssl ecparam -name prime256v1 -genkey -noout -out "$key" 2>/dev/null
  chmod 0600 "$key"
  # A subject of its own (a random OU): peers announce their CA's subject before they
  # authenticate ("dds.ca.sn"), and fjm-controller waits only for peers of its own identity CA
  # (--handshake-stall, deploy/docs/security.md section 8); a stranger with another PKI is then not one.
  # FJM_PKI_CA_OU sets the OU (tests: two PKIs whose CAs have the same subject).
  openssl req -new -x509 -sha256 -key "$key" -out "$cert" -days "$ca_days" \
    -subj "/O=fjm-ailc/OU=${FJM_PKI_CA_OU:-$(openssl rand -hex 4)}/CN=$cn" \
    -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" 2>/dev/null
  chmod 0644 "$cert"
  echo "made $cert"
}

# openssl ca configuration (a throw-away database: serial numbers are random)
cat >"$work/ca.cnf" <<EOF
[ ca ]
default_ca = fjm
[ fjm ]
database = $work/index.txt
new_certs_dir = $work
serial = $work/serial
default_md = sha256
policy = any
unique_subject = no
copy_extensions = none
x509_extensions = leaf
[ any ]
commonName = supplied
organizationName = optional
[ leaf ]
basicConstraints = critical,CA:FALSE
keyUsage = critical,digitalSignature,keyAgreement
EOF
: >"$work/index.txt"

sign_leaf() {  # CSR CERT
  openssl rand -hex 16 >"$work/serial"
  local start=${FJM_PKI_STARTDATE:-$(now_utc)} end=${FJM_PKI_ENDDATE:-$(plus_days_utc "$days")}
  openssl ca -batch -config "$work/ca.cnf" -notext -in "$1" -out "$2" \
    -cert "$out/ca/identity_ca.cert.pem" -keyfile "$out/ca/identity_ca.key.pem" \
    -startdate "$start" -enddate "$end" >/dev/null 2>"$work/ca.err" ||
    { cat "$work/ca.err" >&2; die "openssl ca failed for $2"; }
}

smime_sign() {  # XML P7S
  openssl smime -sign -text -in "$1" -out "$2" \
    -signer "$out/ca/permissions_ca.cert.pem" -inkey "$out/ca/permissions_ca.key.pem" ||
    die "signing $1 failed"
  chmod 0644 "$2"
}

# The governance: one document for the whole domain (deploy/docs/security.md).
#  - no unauthenticated participant; join access control on (a participant must hold valid
#    permissions for the domain);
#  - discovery and liveliness messages encrypted;
#  - commands, plant state, learning and resume topics: payload encrypted (AES-GCM, which also
#    authenticates it); their submessages and the RTPS messages unprotected by default
#    (--metadata-protection, --rtps-protection: the cost of each is in deploy/docs/security.md section 5);
#  - monitoring topics (tracking error, iteration summary): submessages and payload signed, not
#    encrypted: a viewer needs no secret beyond its identity, and the figures are not secret
#    (they are printed);
#  - read and write access control on every topic, including any topic not listed ("*").
write_governance() {
  # the monitoring topics' submessages are always signed: with them unprotected and the payload
  # signed, fjm-monitor (Cyclone DDS 0.10) matched the controller's writers but received nothing
  local f=$1 topics_enc topics_sign monitoring_metadata=SIGN
  topics_enc="fjm/trial_command fjm/plant_state fjm/control_command fjm/learning_chunk fjm/learning_restore fjm/learning_committed fjm/resume_request fjm/resume_reply"
  topics_sign="fjm/tracking_error fjm/iteration_summary"
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>230</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>$rtps_protection</rtps_protection_kind>
      <topic_access_rules>
EOF
    for t in $topics_sign; do
      cat <<EOF
        <topic_rule>
          <topic_expression>$t</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$monitoring_metadata</metadata_protection_kind>
          <data_protection_kind>SIGN</data_protection_kind>
        </topic_rule>
EOF
    done
    for t in $topics_enc '*'; do
      cat <<EOF
        <topic_rule>
          <topic_expression>$t</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$metadata_protection</metadata_protection_kind>
          <data_protection_kind>$payload_protection</data_protection_kind>
        </topic_rule>
EOF
    done
    cat <<'EOF'
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  } >"$f"
}

# Which role publishes and subscribes which topic (deploy/docs/architecture.md section 3).
role_topics() {  # ROLE -> "PUBLISH|SUBSCRIBE"
  case "$1" in
    plant) echo "fjm/plant_state|fjm/trial_command fjm/control_command" ;;
    controller) echo "fjm/trial_command fjm/control_command fjm/tracking_error fjm/iteration_summary fjm/learning_chunk fjm/resume_request|fjm/plant_state fjm/learning_restore fjm/learning_committed fjm/resume_reply" ;;
    memory) echo "fjm/learning_restore fjm/learning_committed fjm/resume_reply|fjm/tracking_error fjm/iteration_summary fjm/learning_chunk fjm/resume_request" ;;
    viewer) echo "|fjm/tracking_error fjm/iteration_summary" ;;
    *) die "internal: unknown role $1" ;;
  esac
}

write_permissions() {  # FILE CN ROLE NOT_BEFORE NOT_AFTER
  local f=$1 cn=$2 role=$3 nb=$4 na=$5 spec pub sub t
  spec=$(role_topics "$role")
  pub=${spec%%|*}
  sub=${spec#*|}
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="fjm_${role}_$cn">
      <subject_name>CN=$cn</subject_name>
      <validity>
        <not_before>$nb</not_before>
        <not_after>$na</not_after>
      </validity>
EOF
    if [ -n "$pub$sub" ]; then
      echo "      <allow_rule>"
      echo "        <domains><id_range><min>0</min><max>230</max></id_range></domains>"
      if [ -n "$pub" ]; then
        echo "        <publish>"
        echo "          <topics>"
        for t in $pub; do echo "            <topic>$t</topic>"; done
        echo "          </topics>"
        echo "        </publish>"
      fi
      if [ -n "$sub" ]; then
        echo "        <subscribe>"
        echo "          <topics>"
        for t in $sub; do echo "            <topic>$t</topic>"; done
        echo "          </topics>"
        echo "        </subscribe>"
      fi
      echo "      </allow_rule>"
    fi
    cat <<EOF
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$f"
}

# Sign XML into P7S unless P7S already holds exactly that XML, signed by this permissions CA.
sign_if_changed() {  # XML P7S
  local xml=$1 p7s=$2
  if [ "$rotate" = 0 ] && [ -s "$p7s" ] &&
     openssl smime -verify -in "$p7s" -CAfile "$out/ca/permissions_ca.cert.pem" -text \
       -out "$work/verified" 2>/dev/null &&
     cmp -s <(tr -d '\r' <"$work/verified") "$xml"; then
    return
  fi
  smime_sign "$xml" "$p7s"
  echo "signed $p7s"
}

# The first 48 bits (hex) of SHA-256 over the DER subject "CN=name" (one UTF8String CN, as
# 'openssl req -subj /CN=name' encodes it): DDS-Security derives the first bits of a participant's
# GUID from this hash, and the participant with the smaller GUID starts the authentication
# handshake.
name_hash() {
  local cn=$1 n=${#1} hex
  [ "$n" -lt 100 ] || die "name too long: $cn"
  hex=$(printf '%s' "$cn" | od -An -tx1 | tr -d ' \n')
  hex=$(printf '30%02x31%02x30%02x06035504030c%02x%s' $((n + 11)) $((n + 9)) $((n + 7)) "$n" "$hex")
  printf "$(sed 's/../\\x&/g' <<<"$hex")" | sha256sum | cut -c1-12
}
# A viewer's common name: NAME itself, or NAME-1, NAME-2, ... the first whose hash is below the
# three Fast DDS services' (fjm-plant, fjm-controller, fjm-memory). Then the viewer (Cyclone DDS,
# fjm-monitor) starts the handshake with each service, proposing ECDH, which Fast DDS 2.9 accepts;
# when Fast DDS 2.9 starts it, it proposes DH+MODP-2048-256 with a public key Cyclone 0.10 cannot
# decode ("Failed to convert octet sequence to ASN1 integer") and the two never authenticate.
# deploy/docs/security.md.
viewer_name() {
  local base=$1 min h i=0 cand=$1 r
  min=ffffffffffff
  for r in plant controller memory; do
    h=$(name_hash "fjm-$r")
    [[ "$h" < "$min" ]] && min=$h
  done
  while :; do
    h=$(name_hash "$cand")
    [[ "$h" < "$min" ]] && { echo "$cand"; return; }
    i=$((i + 1))
    cand="$base-$i"
    [ $i -lt 1000 ] || die "no Cyclone-compatible name found for $base"
  done
}

make_identity() {  # DIR CN ROLE
  local dir="$out/$1" cn=$2 role=$3
  # an existing identity keeps its name (also with --rotate)
  if [ -s "$dir/cert.pem" ]; then
    cn=$(openssl x509 -in "$dir/cert.pem" -noout -subject -nameopt RFC2253 | sed 's/^subject=CN=//')
  elif [ "$role" = viewer ]; then
    cn=$(viewer_name "$cn")
  fi
  mkdir -p "$dir"
  chmod 0755 "$dir"
  local key="$dir/key.pem" cert="$dir/cert.pem" renewed=0
  cp "$out/ca/identity_ca.cert.pem" "$dir/identity_ca.cert.pem"
  cp "$out/ca/permissions_ca.cert.pem" "$dir/permissions_ca.cert.pem"
  chmod 0644 "$dir/identity_ca.cert.pem" "$dir/permissions_ca.cert.pem"
  if [ "$rotate" = 1 ] || [ ! -s "$key" ] || [ ! -s "$cert" ]; then
    openssl ecparam -name prime256v1 -genkey -noout -out "$work/key.pem" 2>/dev/null
    openssl req -new -sha256 -key "$work/key.pem" -subj "/CN=$cn" -out "$work/req.csr" 2>/dev/null
    sign_leaf "$work/req.csr" "$work/cert.pem"
    install -m 0600 "$work/key.pem" "$key"
    install -m 0644 "$work/cert.pem" "$cert"
    renewed=1
    echo "made $cert (CN=$cn)"
  fi
  chmod 0600 "$key"
  # the permissions are valid exactly as long as the certificate
  local nb na
  nb=$(xml_date "$(openssl x509 -in "$cert" -noout -startdate | cut -d= -f2)")
  na=$(xml_date "$(openssl x509 -in "$cert" -noout -enddate | cut -d= -f2)")
  write_permissions "$work/permissions.xml" "$cn" "$role" "$nb" "$na"
  install -m 0644 "$work/permissions.xml" "$dir/permissions.xml"
  install -m 0644 "$work/governance.xml" "$dir/governance.xml"
  if [ "$renewed" = 1 ]; then rm -f "$dir/permissions.p7s"; fi
  sign_if_changed "$dir/permissions.xml" "$dir/permissions.p7s"
  sign_if_changed "$dir/governance.xml" "$dir/governance.p7s"
}

make_ca identity_ca "fjm-ailc identity CA"
make_ca permissions_ca "fjm-ailc permissions CA"
write_governance "$work/governance.xml"

for role in plant controller memory viewer; do
  make_identity "$role" "fjm-$role" "$role"
done
for v in "${viewers[@]}"; do
  make_identity "$v" "$v" viewer
done
# identities added earlier with --viewer: keep them in step (governance, CA copies, --rotate)
for d in "$out"/*/; do
  name=$(basename "$d")
  case "$name" in ca|plant|controller|memory|viewer) continue ;; esac
  [ -s "$d/cert.pem" ] || continue
  printf '%s\n' "${viewers[@]}" | grep -qx -- "$name" && continue
  make_identity "$name" "$name" viewer
done
echo "PKI ready in $out"
