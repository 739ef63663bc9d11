#!/usr/bin/env bash
# The files of plcrt's DDS secure mode (docs/dds.md, "Secure mode"), made with openssl:
#   tools/dds_certs.sh [--force] OUTDIR NAME...
# OUTDIR gets two certificate authorities, as DDS Security keeps them apart (OMG DDS-SECURITY
# 1.1, 9.3 authentication and 9.4 access control): the identity CA signs one identity
# certificate per NAME (subject CN=NAME), the permissions CA signs the governance document
# (what the domain protects) and one permissions document per NAME (what that identity may
# publish and subscribe). Both documents are S/MIME signed (`openssl smime -sign -text`), the
# form 9.4.1.2.3 and 9.4.1.3 require.
#
#   OUTDIR/identity_ca.pem  permissions_ca.pem      the two CA certificates (public)
#   OUTDIR/governance.xml   governance.p7s          the domain rules, and the signed copy DDS reads
#   OUTDIR/NAME/identity.pem identity.key           NAME's certificate and private key
#   OUTDIR/NAME/permissions.xml permissions.p7s     NAME's grant, and the signed copy DDS reads
#   OUTDIR/private/identity_ca.key permissions_ca.key   the CA keys: keep them off the machines
#
# A machine needs OUTDIR without private/ and without the other identities' folders. Rerunnable:
# existing CAs are kept (new names are signed by them), an identity whose certificate still
# verifies against the CA is kept, a document is signed again only when its text changed or its
# signature does not verify. --force makes new CAs, and so new certificates for the NAMEs given
# (any other identity in OUTDIR is then signed by the old CA and no longer valid).
# Keys: EC prime256v1, one of the two kinds DDS:Auth:PKI-DH takes (9.3.1); sha256 signatures.
set -euo pipefail
umask 077

say() { echo "dds_certs: $*"; }
die() { echo "dds_certs: error: $*" >&2; exit 1; }
usage() {
  echo "usage: tools/dds_certs.sh [--force] OUTDIR NAME..." >&2
  echo "  makes an identity CA and a permissions CA in OUTDIR, and for each NAME an identity" >&2
  echo "  certificate (CN=NAME) and a signed permissions document; see docs/dds.md, 'Secure mode'" >&2
  exit 2
}

FORCE=0
ARGS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --force) FORCE=1; shift ;;
    -h|--help) usage ;;
    --) shift; ARGS+=("$@"); break ;;
    -*) echo "dds_certs: unknown option '$1'; expected --force" >&2; usage ;;
    *) ARGS+=("$1"); shift ;;
  esac
done
[ ${#ARGS[@]} -ge 2 ] || { echo "dds_certs: expected OUTDIR and at least one NAME, found ${#ARGS[@]} argument(s)" >&2; usage; }
OUT=${ARGS[0]}
NAMES=("${ARGS[@]:1}")
command -v openssl >/dev/null || die "openssl not found; install Debian's openssl (tools/setup.sh does)"

# A NAME becomes a certificate subject, a folder and a grant name: letters, digits, '_', '-',
# '.', starting with a letter or digit (so no '/', ',' or '=' that would change the subject).
for n in "${NAMES[@]}"; do
  [[ "$n" =~ ^[A-Za-z0-9][A-Za-z0-9_.-]*$ ]] ||
    die "'$n' is not an identity name; expected letters, digits, '_', '-' and '.', starting with a letter or digit"
  [ "$n" != private ] || die "'private' is the folder of the CA keys; choose another identity name"
done

mkdir -p "$OUT/private" || die "cannot create $OUT/private"
chmod 700 "$OUT/private"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Our own openssl configuration, so that the system's openssl.cnf (its default extensions) does
# not decide what the certificates say.
cat >"$tmp/openssl.cnf" <<'EOF'
[req]
distinguished_name = dn
prompt = no
[dn]
[ca_ext]
basicConstraints = critical, CA:TRUE
keyUsage = critical, keyCertSign, cRLSign, digitalSignature
subjectKeyIdentifier = hash
[identity_ext]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid
EOF

newkey() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -pkeyopt ec_param_enc:named_curve -out "$1" 2>"$tmp/err" ||
  die "openssl genpkey for $1 failed: $(cat "$tmp/err")"; }
# The key and the certificate belong together when their public keys are the same.
key_matches() { [ "$(openssl pkey -in "$1" -pubout 2>/dev/null)" = "$(openssl x509 -in "$2" -noout -pubkey 2>/dev/null)" ]; }
# Writes stdin to $1 when the text differs; true when it was written.
update_file() {
  cat >"$tmp/new"
  if [ -f "$1" ] && cmp -s "$tmp/new" "$1"; then return 1; fi
  mv "$tmp/new" "$1"
  chmod 644 "$1"
  return 0
}

# ---- the two CAs (self-signed, 20 years) ----
NEW_CA=0
make_ca() {  # kind, subject
  local cert="$OUT/$1_ca.pem" key="$OUT/private/$1_ca.key"
  if [ $FORCE = 0 ]; then
    if [ -f "$cert" ] && [ -f "$key" ]; then
      key_matches "$key" "$cert" || die "$key is not the key of $cert; restore the pair, or make a new CA with --force"
      say "$1 CA kept ($cert)"
      return
    fi
    [ ! -f "$cert" ] || die "$cert exists without its key $key; restore the key, or make a new CA with --force"
    [ ! -f "$key" ] || die "$key exists without its certificate $cert; restore it, or make a new CA with --force"
  elif [ -f "$cert" ]; then
    say "$1 CA replaced (--force): every identity and document signed by the old one must be made again"
  fi
  newkey "$tmp/ca.key"
  openssl req -config "$tmp/openssl.cnf" -new -x509 -sha256 -days 7300 -key "$tmp/ca.key" -subj "$2" \
    -extensions ca_ext -set_serial "0x$(openssl rand -hex 16)" -out "$tmp/ca.pem" 2>"$tmp/err" ||
    die "openssl req for the $1 CA failed: $(cat "$tmp/err")"
  mv "$tmp/ca.key" "$key"
  mv "$tmp/ca.pem" "$cert"
  chmod 644 "$cert"
  NEW_CA=1
  say "$1 CA made ($cert, key $key)"
}
make_ca identity "/O=plcrt/CN=plcrt identity CA"
make_ca permissions "/O=plcrt/CN=plcrt permissions CA"
ID_CA="$OUT/identity_ca.pem"
PERM_CA="$OUT/permissions_ca.pem"
PERM_KEY="$OUT/private/permissions_ca.key"

# Signs $1 (xml) into $2 (p7s) when the text changed, the signed copy is missing or it does not
# verify against the permissions CA (a new CA, or a copy signed by another).
sign_doc() {  # xml, p7s, changed
  if [ "$3" = 0 ] && [ -f "$2" ] && openssl smime -verify -in "$2" -CAfile "$PERM_CA" -out "$tmp/check" 2>/dev/null &&
    cmp -s <(tr -d '\r' <"$tmp/check" | sed '1,/^$/d') "$1"; then
    say "$2 kept"
    return
  fi
  openssl smime -sign -text -md sha256 -in "$1" -signer "$PERM_CA" -inkey "$PERM_KEY" -out "$tmp/doc.p7s" 2>"$tmp/err" ||
    die "openssl smime -sign of $1 failed: $(cat "$tmp/err")"
  openssl smime -verify -in "$tmp/doc.p7s" -CAfile "$PERM_CA" -out /dev/null 2>"$tmp/err" ||
    die "the signature of $1 does not verify against $PERM_CA: $(cat "$tmp/err")"
  mv "$tmp/doc.p7s" "$2"
  chmod 644 "$2"
  say "$2 signed"
}

# ---- governance (9.4.1.2): who may join, what is protected ----
# Every plcrt_* topic: discovery, liveliness and the RTPS messages encrypted, read and write
# access checked against each participant's permissions, the data and its metadata encrypted.
# An unauthenticated participant is not let in at all, and joining is checked too
# (enable_join_access_control: the permissions must allow the domain). Domains 0..230, the ids a
# document can name (Cyclone's parser refuses more, after the spec's XML schema).
changed=0
update_file "$OUT/governance.xml" <<'EOF' && changed=1
<?xml version="1.0" encoding="utf-8"?>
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
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>plcrt_*</topic_expression>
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
[ $NEW_CA = 0 ] || changed=1
sign_doc "$OUT/governance.xml" "$OUT/governance.p7s" $changed

# "notBefore=Jan  1 00:00:00 2024 GMT" -> 2024-01-01T00:00:00 (the xs:dateTime of 9.4.1.3.2.3).
iso_date() { date -u -d "$1" +%Y-%m-%dT%H:%M:%S; }

# ---- one identity per NAME ----
for n in "${NAMES[@]}"; do
  dir="$OUT/$n"
  mkdir -p "$dir"
  chmod 755 "$dir"
  cert="$dir/identity.pem"
  key="$dir/identity.key"
  if [ -f "$cert" ] && [ -f "$key" ] && key_matches "$key" "$cert" &&
    openssl verify -CAfile "$ID_CA" "$cert" >/dev/null 2>&1 &&
    [ "$(openssl x509 -in "$cert" -noout -subject -nameopt RFC2253)" = "subject=CN=$n" ]; then
    say "$n: identity kept ($cert)"
  else
    newkey "$tmp/id.key"
    openssl req -config "$tmp/openssl.cnf" -new -sha256 -key "$tmp/id.key" -subj "/CN=$n" -out "$tmp/id.csr" 2>"$tmp/err" ||
      die "openssl req for $n failed: $(cat "$tmp/err")"
    openssl x509 -req -sha256 -days 3650 -in "$tmp/id.csr" -CA "$ID_CA" -CAkey "$OUT/private/identity_ca.key" \
      -set_serial "0x$(openssl rand -hex 16)" -extfile "$tmp/openssl.cnf" -extensions identity_ext -out "$tmp/id.pem" 2>"$tmp/err" ||
      die "openssl x509 -req for $n failed: $(cat "$tmp/err")"
    mv "$tmp/id.key" "$key"
    mv "$tmp/id.pem" "$cert"
    chmod 600 "$key"
    chmod 644 "$cert"
    say "$n: identity made ($cert, key $key)"
  fi
  # The grant is valid as long as the certificate, so the document is the same on every run.
  from=$(iso_date "$(openssl x509 -in "$cert" -noout -startdate | sed 's/^notBefore=//')")
  until=$(iso_date "$(openssl x509 -in "$cert" -noout -enddate | sed 's/^notAfter=//')")
  # Permissions (9.4.1.3): NAME may publish and subscribe every plcrt_* topic on every domain a
  # document can name (0..230: Cyclone's parser refuses more, after the spec's XML schema);
  # everything else is denied.
  changed=0
  update_file "$dir/permissions.xml" <<EOF && changed=1
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$n">
      <subject_name>CN=$n</subject_name>
      <validity>
        <not_before>$from</not_before>
        <not_after>$until</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id_range><min>0</min><max>230</max></id_range>
        </domains>
        <publish>
          <topics><topic>plcrt_*</topic></topics>
        </publish>
        <subscribe>
          <topics><topic>plcrt_*</topic></topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  [ $NEW_CA = 0 ] || changed=1
  sign_doc "$dir/permissions.xml" "$dir/permissions.p7s" $changed
done
say "done: $OUT (identities: ${NAMES[*]}); a station uses it with 'dds: {security: DIR, identity: NAME}', a client with --security DIR --identity NAME"
