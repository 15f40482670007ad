#!/usr/bin/env bash
# DDS Security material for one run (deploy/run.sh --secure), made with openssl, nothing
# downloaded: a CA; one identity (ECDSA P-256 key and certificate, subject CN=<identity>) per
# process; the governance document (authentication required, discovery, liveliness and payloads
# encrypted with AES-GCM-GMAC, read and write access control on every topic) and the permissions
# document (each identity may publish and subscribe only its own topics, named
# aquapath/RUN/CHANNEL/TYPE: docs/dds.md), both signed by the CA (S/MIME).
#
#   deploy/pki.sh DIR DOMAIN RUN IDENTITY...
#
# IDENTITY: channel | planner | robot | node:ID[,ID...] (a node process hosting those sensors).
# The files for IDENTITY are DIR/ca.pem, DIR/<name>.pem, DIR/<name>.key (name: node-1_2 for
# node:1,2), DIR/governance.p7s, DIR/permissions.p7s.
set -euo pipefail
[[ $# -ge 4 ]] || { sed -n '2,14p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }
dir="$1" domain="$2" run="$3"; shift 3
command -v openssl >/dev/null || { echo "pki.sh: needs openssl" >&2; exit 2; }
mkdir -p "$dir"
cd "$dir"
umask 077
set -f  # topics such as aquapath/RUN/ctl/*/StepRequest are patterns for DDS, not for the shell
medium=(DepthUpdate PositionReport NextSensor WaypointHandoff RobotQuery Ack)
results=(SensorResult RobotResult PlannerResult)

openssl ecparam -name prime256v1 -genkey -noout -out ca.key 2>/dev/null
openssl req -x509 -new -key ca.key -sha256 -days 3650 -subj "/CN=aquapath CA $run" -out ca.pem 2>/dev/null

# A rule on the topics of TYPES on CHANNELS (each topic is aquapath/CHANNEL/TYPE, in no partition).
rule() {  # rule publish|subscribe "TYPES..." "CHANNELS..."
  local t c
  echo "<$1><topics>"
  for c in $3; do for t in $2; do echo "<topic>aquapath/$c/$t</topic>"; done; done
  echo "</topics></$1>"
}
grants=""
for identity in "$@"; do
  case "$identity" in
    channel)
      name=channel
      allow="$(rule publish "RunOrder LinkStats" "$run/ctl")
$(rule publish "StepRequest" "$run/ctl/*")
$(rule publish "${medium[*]}" "$run/modem/rx/*")
$(rule subscribe "NodeHello StepReply RunOrder LinkStats" "$run/ctl")
$(rule subscribe "${results[*]}" "$run/truth")
$(rule subscribe "${medium[*]}" "$run/modem/tx/*")" ;;
    planner|robot|node:*)
      case "$identity" in
        planner) name=planner ids=(65533) ;;
        robot) name=robot ids=(65534) ;;
        *) list="${identity#node:}"; [[ "$list" =~ ^[0-9]+(,[0-9]+)*$ ]] || { echo "pki.sh: bad identity '$identity'" >&2; exit 2; }
           name="node-${list//,/_}"; IFS=, read -ra ids <<<"$list" ;;
      esac
      steps=() rx=() tx=()
      for i in "${ids[@]}"; do steps+=("$run/ctl/$i"); rx+=("$run/modem/rx/$i"); tx+=("$run/modem/tx/$i"); done
      allow="$(rule publish "${medium[*]}" "${tx[*]}")
$(rule publish "NodeHello StepReply" "$run/ctl")
$(rule publish "${results[*]}" "$run/truth")
$(rule subscribe "RunOrder" "$run/ctl")
$(rule subscribe "StepRequest" "${steps[*]}")
$(rule subscribe "${medium[*]}" "${rx[*]}")" ;;
    *) echo "pki.sh: unknown identity '$identity' (channel | planner | robot | node:IDS)" >&2; exit 2 ;;
  esac
  openssl ecparam -name prime256v1 -genkey -noout -out "$name.key" 2>/dev/null
  openssl req -new -key "$name.key" -subj "/CN=$name" -out "$name.csr" 2>/dev/null
  openssl x509 -req -in "$name.csr" -CA ca.pem -CAkey ca.key -CAcreateserial -days 3650 -sha256 -out "$name.pem" 2>/dev/null
  rm -f "$name.csr"
  grants+="<grant name=\"$name\">
<subject_name>CN=$name</subject_name>
<validity><not_before>2020-01-01T00:00:00</not_before><not_after>2100-01-01T00:00:00</not_after></validity>
<allow_rule>
<domains><id>$domain</id></domains>
$allow
</allow_rule>
<default>DENY</default>
</grant>
"
done

cat >governance.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="omg_shared_ca_governance.xsd">
<domain_access_rules>
<domain_rule>
<domains><id>$domain</id></domains>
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
<metadata_protection_kind>ENCRYPT</metadata_protection_kind>
<data_protection_kind>ENCRYPT</data_protection_kind>
</topic_rule>
</topic_access_rules>
</domain_rule>
</domain_access_rules>
</dds>
XML
cat >permissions.xml <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="omg_shared_ca_permissions.xsd">
<permissions>
$grants</permissions>
</dds>
XML
for doc in governance permissions; do
  openssl smime -sign -in "$doc.xml" -text -out "$doc.p7s" -signer ca.pem -inkey ca.key 2>/dev/null
done
rm -f ca.key ca.srl  # nothing more is signed for this run
set +f
chmod 0644 ./*.pem ./*.p7s ./*.xml
