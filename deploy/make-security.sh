#!/usr/bin/env bash
# Makes what DDS Security needs for a SpinGrasp deployment (deploy/cyclonedds-secure.xml): an identity
# CA and a permissions CA, a signed governance document (authentication required, join access control,
# discovery, liveliness and data encrypted, read/write access control on every topic), and for every
# identity a key, a certificate signed by the identity CA and a signed permissions document granting
# the topics of its role. See deploy/README.md ("DDS Security").
#
#   deploy/make-security.sh --out DIR [options] [IDENTITY ...]
#
# IDENTITY names start with their role: coordinator*, worker*, daemon*, client*, operator*
# (default: coordinator worker daemon client operator). Run again on the same DIR to add identities:
# the CAs (and the governance) are reused, existing identities are kept unless --force.
set -euo pipefail

out=""
days=3650
domains="0-230"
org="SpinGrasp"
force=0
identities=()

usage() {
  cat <<EOF
Usage: deploy/make-security.sh --out DIR [options] [IDENTITY ...]
Makes CAs, identities, governance and permissions for Cyclone DDS Security.

  --out DIR        output folder (created; CA keys go to DIR/ca-private, mode 0700)
  --days N         validity of certificates and permissions (default: $days)
  --domains A-B    DDS domain ids the governance and permissions cover (default: $domains)
  --org NAME       O= of every subject (default: $org); a second CA for tests may use another
  --force          re-make identities that exist already
  -h, --help       this text

IDENTITY: [A-Za-z0-9._-]+ starting with its role:
  coordinator*  publishes ScenarioAnnouncement, TaskAssignment, ResultAck, CoordinatorStatus;
                subscribes WorkerStatus, WorkRequest, TaskResult
  worker*       publishes WorkerStatus, WorkRequest, TaskResult;
                subscribes ScenarioAnnouncement, TaskAssignment, ResultAck
  daemon*       subscribes PlanRequest; publishes PlanReply (in every partition); PlanDaemonStatus both
  client*       publishes PlanRequest; subscribes PlanReply (in every partition)
  operator*     subscribes CoordinatorStatus, WorkerStatus (spingrasp-status --live-s)
Default identities: coordinator worker daemon client operator.

Per identity DIR/<name>/: cert.pem, key.pem (0600), permissions.xml, permissions.p7s.
Shared: DIR/identity_ca.pem, DIR/permissions_ca.pem, DIR/governance.xml, DIR/governance.p7s.
A process uses identity <name> with SPINGRASP_SECURITY_DIR=DIR SPINGRASP_IDENTITY=<name> and
CYCLONEDDS_URI=file://<network config>,file://<repo>/deploy/cyclonedds-secure.xml.
Exit codes: 0 done, 2 bad arguments, 3 openssl failed.
EOF
}

die() { echo "make-security.sh: $*" >&2; exit 2; }

while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) [[ $# -ge 2 ]] || die "--out needs a value"; out="$2"; shift 2 ;;
    --days) [[ $# -ge 2 ]] || die "--days needs a value"; days="$2"; shift 2 ;;
    --domains) [[ $# -ge 2 ]] || die "--domains needs a value"; domains="$2"; shift 2 ;;
    --org) [[ $# -ge 2 ]] || die "--org needs a value"; org="$2"; shift 2 ;;
    --force) force=1; shift ;;
    -h|--help) usage; exit 0 ;;
    -*) usage >&2; die "unknown option '$1'" ;;
    *) identities+=("$1"); shift ;;
  esac
done
[[ -n "$out" ]] || { usage >&2; die "--out is required"; }
[[ "$days" =~ ^[1-9][0-9]*$ ]] || die "--days must be a positive integer, got '$days'"
[[ "$domains" =~ ^([0-9]+)-([0-9]+)$ ]] || die "--domains must be A-B, got '$domains'"
domain_min="${BASH_REMATCH[1]}"
domain_max="${BASH_REMATCH[2]}"
[[ "$domain_min" -le "$domain_max" && "$domain_max" -le 232 ]] || die "--domains: need A <= B <= 232, got '$domains'"
[[ "$org" =~ ^[A-Za-z0-9._-]+$ ]] || die "--org must match [A-Za-z0-9._-]+, got '$org'"
[[ ${#identities[@]} -gt 0 ]] || identities=(coordinator worker daemon client operator)
for name in "${identities[@]}"; do
  [[ "$name" =~ ^(coordinator|worker|daemon|client|operator)[A-Za-z0-9._-]*$ ]] ||
    die "identity '$name': must match [A-Za-z0-9._-]+ and start with coordinator, worker, daemon, client or operator"
done
command -v openssl >/dev/null || { echo "make-security.sh: openssl not found (apt-get install openssl)" >&2; exit 3; }

ssl() {
  local log
  if ! log="$(openssl "$@" 2>&1)"; then
    echo "make-security.sh: openssl $1 failed:" >&2
    echo "$log" >&2
    exit 3
  fi
}

umask 077
mkdir -p "$out/ca-private"
chmod 700 "$out/ca-private"
out="$(cd "$out" && pwd)"
private="$out/ca-private"

# Both CAs: EC P-256 (supported by Cyclone's built-in PKI-DH authentication), self-signed.
make_ca() {  # name file
  local name="$1" file="$2"
  [[ -s "$private/$file.key" && -s "$out/$file.pem" ]] && return 0
  ssl ecparam -name prime256v1 -genkey -noout -out "$private/$file.key"
  ssl req -x509 -new -key "$private/$file.key" -sha256 -days "$days" \
      -subj "/C=NL/O=$org/CN=$org $name" -out "$out/$file.pem"
  chmod 644 "$out/$file.pem"
}
make_ca "Identity CA" identity_ca
make_ca "Permissions CA" permissions_ca

sign() {  # in.xml out.p7s: S/MIME, signed by the permissions CA, as the access-control plugin reads it
  ssl smime -sign -in "$1" -text -out "$2" -signer "$out/permissions_ca.pem" -inkey "$private/permissions_ca.key"
  chmod 644 "$1" "$2"
}

# Governance: no unauthenticated participant, joining needs valid permissions, everything encrypted,
# and every topic under read and write access control.
if [[ ! -s "$out/governance.p7s" || $force -eq 1 ]]; then
  cat >"$out/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$domain_min</min><max>$domain_max</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
  sign "$out/governance.xml" "$out/governance.p7s"
fi

topics_xml() {  # publish|subscribe topic...
  local kind="$1"; shift
  echo "        <$kind><topics>"
  for t in "$@"; do echo "          <topic>spingrasp_$t</topic>"; done
  # The planning daemon's replies go to a partition per client (docs/client-protocol.md): its and
  # the clients' rules cover every partition; a rule without <partitions> covers the default one only.
  if [[ "$plan_partitions" -eq 1 ]]; then
    echo "        </topics><partitions><partition>*</partition></partitions></$kind>"
  else
    echo "        </topics></$kind>"
  fi
}

not_before="$(date -u +%Y-%m-%dT%H:%M:%S -d '-1 day')"
not_after="$(date -u +%Y-%m-%dT%H:%M:%S -d "+$days days")"
for name in "${identities[@]}"; do
  dir="$out/$name"
  if [[ -s "$dir/permissions.p7s" && $force -eq 0 ]]; then
    echo "make-security.sh: identity '$name' exists, kept (--force to re-make)" >&2
    continue
  fi
  mkdir -p "$dir"
  chmod 755 "$dir"
  # Subject without spaces after commas: the permissions' subject_name must equal the certificate's.
  subject_dn="CN=$name,O=$org,C=NL"
  ssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem"
  ssl req -new -key "$dir/key.pem" -subj "/C=NL/O=$org/CN=$name" -out "$dir/cert.csr"
  ssl x509 -req -in "$dir/cert.csr" -CA "$out/identity_ca.pem" -CAkey "$private/identity_ca.key" \
      -CAcreateserial -CAserial "$private/identity_ca.srl" -days "$days" -sha256 -out "$dir/cert.pem"
  rm -f "$dir/cert.csr"
  chmod 644 "$dir/cert.pem"
  chmod 600 "$dir/key.pem"
  case "$name" in
    coordinator*) pub=(ScenarioAnnouncement TaskAssignment ResultAck CoordinatorStatus)
                  sub=(WorkerStatus WorkRequest TaskResult) ;;
    worker*)      pub=(WorkerStatus WorkRequest TaskResult)
                  sub=(ScenarioAnnouncement TaskAssignment ResultAck) ;;
    daemon*)      pub=(PlanReply PlanDaemonStatus); sub=(PlanRequest PlanDaemonStatus) ;;
    client*)      pub=(PlanRequest); sub=(PlanReply) ;;
    operator*)    pub=(); sub=(CoordinatorStatus WorkerStatus) ;;
  esac
  plan_partitions=0
  case "$name" in daemon*|client*) plan_partitions=1 ;; esac
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>$subject_dn</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        <domains><id_range><min>$domain_min</min><max>$domain_max</max></id_range></domains>
EOF
    [[ ${#pub[@]} -gt 0 ]] && topics_xml publish "${pub[@]}"
    [[ ${#sub[@]} -gt 0 ]] && topics_xml subscribe "${sub[@]}"
    cat <<EOF
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } >"$dir/permissions.xml"
  sign "$dir/permissions.xml" "$dir/permissions.p7s"
  echo "make-security.sh: identity '$name' ($subject_dn) in $dir" >&2
done
echo "make-security.sh: done; CA keys in $private (keep them off the compute nodes)" >&2
