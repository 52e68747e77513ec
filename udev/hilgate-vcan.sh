#!/bin/sh
# Creates virtual CAN buses vcan0..vcan(N-1) for hilgate (default N=4): `hilgate-vcan.sh [N]`.
# `hilgate-vcan.sh --remove [N]` deletes them. Needs root and the vcan module (linux-modules-extra on some distros).
set -eu
action=add
if [ "${1:-}" = "--remove" ]; then action=remove; shift; fi
count="${1:-4}"
modprobe vcan 2>/dev/null || true
modprobe can-gw 2>/dev/null || true
i=0
while [ "$i" -lt "$count" ]; do
    name="vcan$i"
    if [ "$action" = remove ]; then
        ip link delete "$name" 2>/dev/null || true
    else
        ip link show "$name" >/dev/null 2>&1 || ip link add dev "$name" type vcan
        ip link set "$name" txqueuelen 1000 up
    fi
    i=$((i + 1))
done
