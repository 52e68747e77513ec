#!/usr/bin/env bash
# `hilgate check`: a good configuration passes without opening devices; every error is file:line: message.
set -euo pipefail
h=${HILGATE:?}
src=${HILGATE_SOURCE_DIR:?}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$h" check "$src/examples/demo.toml" | grep -q "OK: 7 buses, 18 parameters, 5 faults" || fail "demo.toml"
[ ! -e /dev/nonexistent-ttyUSB9 ]
# a device that does not exist is fine for check (nothing is opened)
cat >"$dir/real.toml" <<'TOML'
[[bus]]
name = "adc"
kind = "a429"
port = "/dev/nonexistent-ttyUSB9"
[[sensor]]
name = "adc"
type = "air_data"
[[parameter]]
name = "alt"
model = "adc.pressure_altitude_m"
source = { bus = "adc", label = "203", equipment = "adc" }
TOML
"$h" check "$dir/real.toml" >/dev/null || fail "check opened a device"

expect_error() {  # file, expected message fragment
    set +e
    err=$("$h" check "$1" 2>&1)
    rc=$?
    set -e
    [ "$rc" = 2 ] || fail "$1: exit $rc, not 2 ($err)"
    case "$err" in *"$2"*) ;; *) fail "$1: expected '$2', got '$err'" ;; esac
}
sed 's/label = "203"/label = "208"/' "$dir/real.toml" >"$dir/bad-label.toml"
expect_error "$dir/bad-label.toml" "$dir/bad-label.toml:11: label '208' is not three octal digits"
sed 's/adc.pressure_altitude_m/adc.no_such_output/' "$dir/real.toml" >"$dir/bad-model.toml"
expect_error "$dir/bad-model.toml" "$dir/bad-model.toml:10: no sensor output 'adc.no_such_output'"
printf '[bench]\nspeeed = 3\n' >"$dir/typo.toml"
expect_error "$dir/typo.toml" "$dir/typo.toml:2: unknown key 'speeed' in [bench]"
printf '[[bus]]\nname = "x"\nkind = "a429"\nport = "/dev/x"\n[[parameter]]\nname = "p"\nmodel = "a.b"\nsource = { bus = "y", label = "203" }\n' >"$dir/nobus.toml"
expect_error "$dir/nobus.toml" "$dir/nobus.toml:8: no [[bus]] named 'y'"
printf 'include = ["missing.toml"]\n' >"$dir/inc.toml"
expect_error "$dir/inc.toml" "missing.toml"
printf '[bench\n' >"$dir/syntax.toml"
expect_error "$dir/syntax.toml" "$dir/syntax.toml:1:"
echo "check: all cases behave"
