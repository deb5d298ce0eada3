#!/usr/bin/env bash
# DDS Security material for one experiment: an experiment CA, one identity per host, and the
# signed access-control documents Cyclone DDS's built-in plugins (authentication, access control,
# cryptography: DDS Security 1.1, PKI-DH, AES-GCM) need. With it on, a participant without a
# certificate of this CA, or with one of another CA, neither reads nor writes any topic of the
# experiment: it is not authenticated, so no endpoint of ours matches it.
#
#   deploy/security.sh NAME [--hosts FILE] [--out DIR] [--days N]
#
# NAME      experiment.name (the permissions allow partition ssc.NAME only)
# --hosts   one host per line, its first word the host's name or address (the launcher's hosts
#           file: later words, roles and actor counts, are ignored; '#' starts a comment);
#           default: one host, "localhost"
# --out     default runs/NAME/security (relative to the repository)
# --days    validity of the certificates and permissions (default 365)
#
# Writes (a second run keeps the CA and its keys, so adding a host keeps every other host's
# material valid; it rewrites the host directories):
#   DIR/ca/identity_ca.key, DIR/ca/permissions_ca.key   the CA keys: keep them on the first host
#   DIR/identity_ca.pem, DIR/permissions_ca.pem          self-signed CA certificates
#   DIR/governance.xml (+ .p7s, signed)                  every topic of domains 0..230 (the most
#        Cyclone 0.10's access-control parser takes: domains 231-232 cannot be secured): discovery,
#        liveliness and payloads encrypted, submessages signed, unauthenticated participants
#        refused, join / read / write access control on
#   DIR/hosts/HOST/  what that host needs and nothing of the others: cert.pem and key.pem (its
#        identity, subject CN=HOST,O=ssc NAME), permissions.xml (+ .p7s, signed: topics ssc_*,
#        partition ssc.NAME, publish and subscribe, default DENY), and copies of identity_ca.pem,
#        permissions_ca.pem and governance.p7s
# Every key is EC prime256v1 (one of the two kinds the plugins accept, with RSA-2048; faster
# handshakes). Documents are S/MIME-signed by the permissions CA (openssl smime -sign).
#
# Turning it on (what the launcher does for a multi-host run; loopback runs stay off unless asked):
#   deploy/security.sh NAME --hosts HOSTS                      # once, on the first host
#   copy runs/NAME/security/hosts/HOST/ to each HOST           # e.g. scp -r; same path is simplest
#   every process on HOST: --set transport.security_dir=<that directory>
# transport.security_dir (empty: off) makes a process put the Security section into its
# generated Cyclone DDS XML, the six files of its directory (all but permissions.xml) as file:
# URIs; a missing or empty file is a one-line error naming it, before any participant is made.
# Every process of the experiment needs it, the operator's tools too (monitor, dds_probe: the
# directory of the host they run on): a secure participant and a plain one never match.
# The domain id must be 0..230 (checked at start-up).
set -euo pipefail

usage() { echo "usage: $0 NAME [--hosts FILE] [--out DIR] [--days N]" >&2; exit 2; }
[[ $# -ge 1 ]] || usage
name=$1; shift
[[ "$name" =~ ^[A-Za-z0-9_.-]+$ ]] || { echo "security: experiment name '$name' must be [A-Za-z0-9_.-]+" >&2; exit 2; }
hosts_file=""
out=""
days=365
while [[ $# -gt 0 ]]; do
  case "$1" in
    --hosts) [[ $# -ge 2 ]] || usage; hosts_file=$2; shift 2 ;;
    --out) [[ $# -ge 2 ]] || usage; out=$2; shift 2 ;;
    --days) [[ $# -ge 2 ]] || usage; days=$2; shift 2 ;;
    *) echo "security: unknown argument '$1'" >&2; usage ;;
  esac
done
[[ "$days" =~ ^[0-9]+$ && "$days" -ge 1 ]] || { echo "security: --days must be a positive integer, got '$days'" >&2; exit 2; }
command -v openssl >/dev/null || { echo "security: openssl not found (deploy/install_deps.sh installs it)" >&2; exit 1; }
if [[ -z "$out" ]]; then
  out="$(cd "$(dirname "$0")/.." && pwd)/runs/$name/security"
fi

hosts=()
if [[ -n "$hosts_file" ]]; then
  [[ -r "$hosts_file" ]] || { echo "security: hosts file '$hosts_file' cannot be read" >&2; exit 2; }
  while read -r first _; do
    first=${first%%#*}
    [[ -z "$first" ]] && continue
    [[ "$first" =~ ^[A-Za-z0-9_.:-]+$ ]] || { echo "security: bad host '$first' in '$hosts_file'" >&2; exit 2; }
    hosts+=("$first")
  done < "$hosts_file"
  [[ ${#hosts[@]} -gt 0 ]] || { echo "security: hosts file '$hosts_file' lists no hosts" >&2; exit 2; }
else
  hosts=(localhost)
fi

mkdir -p "$out/ca" "$out/hosts"
chmod 700 "$out/ca"
out=$(cd "$out" && pwd)
log="$out/openssl.log"
: > "$log"
ossl() { openssl "$@" >>"$log" 2>&1 || { echo "security: openssl $1 failed (see $log)" >&2; exit 1; }; }
newkey() { ( umask 077; ossl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$1" ); }

# The two CAs (identity: signs host certificates; permissions: signs the XML documents).
for ca in identity permissions; do
  if [[ ! -f "$out/ca/${ca}_ca.key" || ! -f "$out/${ca}_ca.pem" ]]; then
    newkey "$out/ca/${ca}_ca.key"
    ossl req -x509 -new -key "$out/ca/${ca}_ca.key" -days $((days + 1)) -sha256 \
      -subj "/O=ssc $name/CN=ssc $name $ca CA" -out "$out/${ca}_ca.pem"
  fi
done

not_before=$(date -u -d '-1 hour' +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)

sign() {  # sign IN.xml -> IN.p7s (S/MIME, signer certificate included)
  ossl smime -sign -text -in "$1" -out "${1%.xml}.p7s" -signer "$out/permissions_ca.pem" -inkey "$out/ca/permissions_ca.key"
}

cat > "$out/governance.xml" <<EOF
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign "$out/governance.xml"

[[ -f "$out/ca/serial" ]] || openssl rand -hex 16 > "$out/ca/serial"
for host in "${hosts[@]}"; do
  dir="$out/hosts/$host"
  rm -rf "$dir"
  mkdir -p "$dir"
  chmod 700 "$dir"
  newkey "$dir/key.pem"
  ossl req -new -key "$dir/key.pem" -subj "/O=ssc $name/CN=$host" -out "$dir/cert.csr"
  ossl x509 -req -in "$dir/cert.csr" -CA "$out/identity_ca.pem" -CAkey "$out/ca/identity_ca.key" \
    -CAserial "$out/ca/serial" -days "$days" -sha256 -out "$dir/cert.pem"
  rm -f "$dir/cert.csr"
  subject=$(openssl x509 -noout -subject -nameopt RFC2253 -in "$dir/cert.pem")
  subject=${subject#subject=}
  cat > "$dir/permissions.xml" <<EOF
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="ssc_${name}_${host}">
      <subject_name>${subject}</subject_name>
      <validity><not_before>${not_before}</not_before><not_after>${not_after}</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        <publish>
          <topics><topic>ssc_*</topic></topics>
          <partitions><partition>ssc.${name}</partition></partitions>
        </publish>
        <subscribe>
          <topics><topic>ssc_*</topic></topics>
          <partitions><partition>ssc.${name}</partition></partitions>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  sign "$dir/permissions.xml"
  cp "$out/identity_ca.pem" "$out/permissions_ca.pem" "$out/governance.p7s" "$dir/"
done
rm -f "$log"
echo "security: experiment '$name': CA and ${#hosts[@]} host identities in $out"
for host in "${hosts[@]}"; do echo "  $host: --set transport.security_dir=$out/hosts/$host"; done
