#!/bin/bash
# The emulated FTDI adapter unplugged and replugged 100x through the qemu monitor (device_del / device_add over
# QMP, from the host half) while `hilgate run` reads it: reopens counted, words resume after every replug, no
# word mixed across a reopen. Both halves are serial_ftdi_replug.py (see its docstring for the counts checked).
# vm-options: --ftdi HG0001 --ftdi-feed --host serial_ftdi_replug.py
set -euo pipefail
: "${HILGATE:?}" "${HILGATE_SOURCE_DIR:?}" "${HILGATE_VM_RUN:?}"
exec /usr/bin/python3 "$HILGATE_SOURCE_DIR/tests/vm/serial_ftdi_replug.py"
