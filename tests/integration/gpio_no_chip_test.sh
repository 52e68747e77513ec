#!/usr/bin/env bash
# `hilgate gpio` on a machine without GPIO chips (this kernel has none): a clear message and exit 2, not an
# obscure failure. Also checks the same through --dev-dir on an empty directory and a non-device file, so
# the test means something even on a machine that has chips.
set -u
: "${HILGATE:?HILGATE must point at the hilgate binary}"
fail=0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

expect() {  # expect NAME WANT_RC WANT_STDERR_SUBSTRING -- ARGS...
    local name=$1 want_rc=$2 want_err=$3
    shift 4
    "$HILGATE" "$@" >"$work/out" 2>"$work/err"
    local rc=$?
    if [[ $rc -ne $want_rc ]]; then
        echo "FAIL $name: exit $rc, want $want_rc (stderr: $(cat "$work/err"))"
        fail=1
    elif ! grep -qF -- "$want_err" "$work/err"; then
        echo "FAIL $name: stderr lacks '$want_err': $(cat "$work/err")"
        fail=1
    elif [[ $(wc -l <"$work/err") -ne 1 ]]; then
        echo "FAIL $name: want exactly one line on stderr, got: $(cat "$work/err")"
        fail=1
    else
        echo "ok   $name"
    fi
}

if ! compgen -G "/dev/gpiochip*" >/dev/null; then
    expect "list, no chips" 2 "no GPIO chips found (/dev/gpiochip*)" -- gpio list
    expect "get, no chips" 2 "no GPIO chips found (/dev/gpiochip*)" -- gpio get gpiochip0 17
    expect "set, no chips" 2 "no GPIO chips found (/dev/gpiochip*)" -- gpio set gpiochip0 17=1
    expect "watch, no chips" 2 "no GPIO chips found (/dev/gpiochip*)" -- gpio watch gpiochip0 WOW --debounce 5
else
    echo "skip /dev checks: this machine has GPIO chips"
fi

mkdir "$work/empty" "$work/fake"
: >"$work/fake/gpiochip0"
expect "list, empty dev dir" 2 "no GPIO chips found ($work/empty/gpiochip*)" -- gpio list --dev-dir "$work/empty"
expect "get, empty dev dir" 2 "no GPIO chips found ($work/empty/gpiochip*)" -- gpio get 0 1 --dev-dir "$work/empty"
expect "list, not a device" 2 "$work/fake/gpiochip0: not a GPIO character device" -- gpio list --dev-dir "$work/fake"
expect "bad value" 2 "unknown line value '2'" -- gpio set gpiochip0 17=2
expect "bad debounce" 2 "bad duration" -- gpio watch gpiochip0 17 --debounce soon
expect "unknown verb" 2 "unknown gpio verb" -- gpio blink

"$HILGATE" help gpio >"$work/manual" || { echo "FAIL help gpio: exit $?"; fail=1; }
for section in SYNOPSIS DESCRIPTION OPTIONS EXAMPLES "EXIT STATUS" "gpio watch CHIP LINE"; do
    grep -qF "$section" "$work/manual" || { echo "FAIL manual lacks '$section'"; fail=1; }
done
exit $fail
