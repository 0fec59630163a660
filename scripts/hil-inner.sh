#!/bin/sh
# The HIL suites, run where vcan0 exists (called by scripts/hil.sh, natively or inside UML).
#   hil-inner.sh BUILD_DIR tests|bench
set -u
build=$1
suite=$2
src=$(cd "$(dirname "$0")/.." && pwd)
. "$src/tests/can/hil_wait.sh"
echo "hil environment: ${SLICEGRASP_HIL_ENV:-unknown}"
ip link show vcan0 || { echo "hil: vcan0 missing"; exit 1; }
fail=0
case "$suite" in
  tests)
    echo "==== hil: driver + mock tests (doctest)"
    "$build/tests/can/test_can.hil" || fail=1
    echo "==== hil: independent peers (can-utils, python-can) and the command-line tools"
    sh "$src/tests/can/hil_peers.sh" "$build" "$src" || fail=1
    echo "==== hil: slicegrasp log / ctl beside candump, canplayer and python-can"
    sh "$src/tests/can/hil_canlog.sh" "$build" "$src" || fail=1
    ;;
  bench)
    echo "==== hil: benchmark, recorded by slicegrasp log (stopped by SIGINT: no frame may be lost)"
    cap=$(mktemp -d /tmp/slicegrasp-capture.XXXXXX)
    "$build/host_tools/slicegrasp" log vcan0 -o "$cap/bench.log" > "$cap/log.out" 2> "$cap/log.err" &
    logger=$!
    # the mock's first frames must find the logger's socket bound: wait for its
    # "recording" line (a fixed 0.3 s was too short once on a loaded machine)
    wait_for "$cap/log.out" recording || { echo "hil: slicegrasp log did not start: $(cat "$cap/log.err")"; fail=1; }
    "$build/tests/can/bench_can.hil" > "$cap/bench.out" || fail=1
    cat "$cap/bench.out"
    kill -INT $logger
    wait $logger || { echo "hil: slicegrasp log failed: $(cat "$cap/log.err")"; fail=1; }
    cat "$cap/log.out"
    sent=$(sed -n 's/.*mock sent by id: //p' "$cap/bench.out")
    gaps=$(sed -n 's/.*mock sample-counter gaps in what it sent: //p' "$cap/bench.out")
    python3 "$src/tests/can/hil_canlog_check.py" counts "$cap/bench.json" "$cap/bench.log" "$sent" "$gaps" || fail=1
    rm -rf "$cap"
    ;;
  trial)
    sh "${SLICEGRASP_HIL_TRIAL:?}" || fail=1
    ;;
  *) echo "unknown suite $suite"; exit 2 ;;
esac
exit $fail
