#!/bin/sh
# HIL checks with independent peers and the command-line tools (run by scripts/hil-inner.sh).
#   hil_peers.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
tmp=$(mktemp -d /tmp/slicegrasp-peers.XXXXXX)
fail=0
note() { echo "hil_peers: $*"; }

# 1. can-utils: cansend a VERSION_REQ (0x02E, DLC 0), candump must show VERSION 0x02F
#    with protocol 1.0, firmware 0.1.0, hardware 1, node 1, boot reason 3 (on request):
#    bytes 01 00 00 01 00 01 01 03 (docs/can.md, VERSION).
"$build/drivers/slicegrasp-mock" --duration 8 > "$tmp/mock1.log" 2>&1 &
mock=$!
sleep 0.7
timeout 8 candump -L -n 1 vcan0,02F:7FF > "$tmp/candump.log" 2>&1 &
dump=$!
sleep 1
for i in 1 2 3 4 5; do  # candump may bind late on a loaded machine: ask until it has its frame
  kill -0 $dump 2>/dev/null || break
  cansend vcan0 02E#
  sleep 0.5
done
wait $dump
if grep -q "vcan0 02F#0100000100010103" "$tmp/candump.log"; then
  note "can-utils VERSION_REQ -> $(cat "$tmp/candump.log")"
else
  note "FAILED: candump saw: $(cat "$tmp/candump.log")"; fail=1
fi
kill $mock 2>/dev/null
wait $mock 2>/dev/null

# 2. python-can peer with its own CRC and layouts
"$build/drivers/slicegrasp-mock" > "$tmp/mock2.log" 2>&1 &
mock=$!
sleep 0.7
timeout 60 python3 "$src/tests/can/hil_peer.py" || { note "FAILED: python-can peer; mock log:"; cat "$tmp/mock2.log"; fail=1; }
kill $mock 2>/dev/null
wait $mock 2>/dev/null

# 3. the tools end to end: slicegrasp plan -> slicegrasp-mock --plan -> slicegrasp-gripper --plan
( cd "$src" && timeout 120 "$build/host_tools/slicegrasp" plan data/bottle.obj --json "$tmp/plan.json" > /dev/null ) \
  || { note "FAILED: slicegrasp plan"; fail=1; }
( cd "$src" && exec "$build/drivers/slicegrasp-mock" --plan "$tmp/plan.json" ) > "$tmp/mock3.log" 2>&1 &
mock=$!
sleep 1
if timeout 30 "$build/drivers/slicegrasp-gripper" --plan "$tmp/plan.json" --open > "$tmp/gripper.log" 2>&1; then
  cat "$tmp/gripper.log"
  grep -q "finger0 .* contact 1" "$tmp/gripper.log" || { note "FAILED: finger 0 reports no contact"; fail=1; }
else
  note "FAILED: slicegrasp-gripper"; cat "$tmp/gripper.log"; cat "$tmp/mock3.log"; fail=1
fi
kill $mock 2>/dev/null
wait $mock 2>/dev/null
grep "stops" "$tmp/mock3.log"
rm -rf "$tmp"
[ $fail -eq 0 ] && note "all passed"
exit $fail
