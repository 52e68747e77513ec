#!/bin/bash
# The SocketCanBus unit tests on real vcan0..3 (on the host they can only check the no-CAN fallback).
set -euo pipefail
exec env HILGATE_REQUIRE_CAN=1 "${HILGATE_TEST_DRIVERS:?test_drivers not built}" -sf='*socketcan*'
