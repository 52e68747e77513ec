#!/bin/bash
# vcan0 taken down and up 50x while `hilgate run` reads and writes it (can_vcan_flap.py says what is counted).
# vm-options: --vcan 1
set -euo pipefail
: "${HILGATE:?}" "${HILGATE_SOURCE_DIR:?}"
exec /usr/bin/python3 "$HILGATE_SOURCE_DIR/tests/vm/can_vcan_flap.py"
