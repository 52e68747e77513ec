#!/usr/bin/env bash
# The `hilgate a429` contract from DESIGN.md, checked against hand-computed words.
set -euo pipefail
h=${HILGATE:?}
fail() { echo "FAIL: $*" >&2; exit 1; }
expect_eq() { [ "$1" = "$2" ] || fail "expected '$2', got '$1' ($3)"; }

out=$("$h" a429 decode 0x657E40C1)
expect_eq "$out" '{"word":"0x657E40C1","label":"203","sdi":0,"ssm":3,"ssm_meaning":"normal","parity_ok":false,"name":"pressure_altitude","unit":"ft","value":45000}' "contract example"

# readable order: low byte 0x83 reads as label 203
out=$("$h" a429 decode --label-order readable 0x657E4083)
case "$out" in *'"label":"203"'*'"value":45000'*) ;; *) fail "readable order: $out" ;; esac

# encode gives odd parity: 45000 ft, SSM normal -> 0xE57E40C1
expect_eq "$("$h" a429 encode 203 45000 --ssm 3)" "0xE57E40C1" "encode 203"
expect_eq "$("$h" a429 encode 203 45000 --label-order readable)" "0xE57E4083" "encode readable"

# 20-bit words have no SDI
out=$("$h" a429 decode "$("$h" a429 encode 310 45.5)")
case "$out" in *'"sdi":null'*'"name":"present_position_latitude"'*'"value":45.5'*) ;; *) fail "310: $out" ;; esac

# unknown label: name and value null
out=$("$h" a429 decode 0x60000014)
case "$out" in *'"name":null'*'"value":null'*) ;; *) fail "unknown label: $out" ;; esac

# BCD DME 201: 123.45 NM
out=$("$h" a429 decode "$("$h" a429 encode 201 123.45)")
case "$out" in *'"value":123.45'*) ;; *) fail "bcd: $out" ;; esac

# bad input: one line on stderr, exit 2
for args in "decode xyz" "decode 0x1657E40C1" "encode 208 1" "encode 203 200000" "encode 277 1" "encode 203 abc" \
            "decode --label-order sideways 0x1" "encode 310 1 --sdi 2"; do
    set +e
    err=$("$h" a429 $args 2>&1 >/dev/null)
    rc=$?
    set -e
    [ "$rc" = 2 ] || fail "'a429 $args' exited $rc, not 2"
    [ "$(printf '%s\n' "$err" | wc -l)" = 1 ] || fail "'a429 $args' printed more than one line: $err"
done

# a label file with an error reports file:line
bad=$(mktemp --suffix=.toml)
printf '[[label]]\nlabel = "203"\nequipment = "adc"\nname = "x"\nencoding = "bnr"\nrange = 1\nsig_bits = 40\n' > "$bad"
set +e
err=$("$h" a429 decode --labels "$bad" 0x1 2>&1)
rc=$?
set -e
rm -f "$bad"
[ "$rc" = 2 ] || fail "bad label file exited $rc"
case "$err" in *"$bad:7: sig_bits must be 1..20"*) ;; *) fail "bad label file message: $err" ;; esac

"$h" help a429 | grep -q "SYNOPSIS" || fail "help a429"
echo "a429 CLI contract: all checks passed"
