#!/bin/sh
# The HIL suites, run where vcan0 exists (called by scripts/hil.sh, natively or inside UML).
#   hil-inner.sh BUILD_DIR tests|bench
set -u
build=$1
suite=$2
src=$(cd "$(dirname "$0")/.." && pwd)
echo "hil environment: ${SLICEGRASP_HIL_ENV:-unknown}"
ip link show vcan0 || { echo "hil: vcan0 missing"; exit 1; }
fail=0
case "$suite" in
  tests)
    echo "==== hil: driver + mock tests (doctest)"
    "$build/tests/can/test_can.hil" || fail=1
    echo "==== hil: independent peers (can-utils, python-can) and the command-line tools"
    sh "$src/tests/can/hil_peers.sh" "$build" "$src" || fail=1
    ;;
  bench)
    echo "==== hil: benchmark"
    "$build/tests/can/bench_can.hil" || fail=1
    ;;
  trial)
    sh "${SLICEGRASP_HIL_TRIAL:?}" || fail=1
    ;;
  *) echo "unknown suite $suite"; exit 2 ;;
esac
exit $fail
