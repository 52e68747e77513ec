#!/bin/sh
# Installs hilgate's udev rules for serial converters and reloads udev. Run as root.
#   udev/install.sh            install udev/60-hilgate-serial.rules to /etc/udev/rules.d and trigger ttys
#   udev/install.sh --dry-run  show what would be done
set -eu
here=$(cd "$(dirname "$0")" && pwd)
dest=${HILGATE_UDEV_DIR:-/etc/udev/rules.d}
run() { if [ "${dry:-0}" = 1 ]; then echo "+ $*"; else "$@"; fi; }
[ "${1:-}" = "--dry-run" ] && dry=1
for rules in "$here"/*serial*.rules; do
    run install -m 0644 "$rules" "$dest/$(basename "$rules")"
done
if command -v udevadm >/dev/null 2>&1; then
    run udevadm control --reload-rules
    run udevadm trigger --subsystem-match=tty --action=add
else
    echo "udevadm not found: rules copied, reload udev yourself" >&2
fi
echo "installed; users of the converters must be in group dialout (usermod -aG dialout USER)"
