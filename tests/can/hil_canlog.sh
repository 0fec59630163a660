#!/bin/sh
# HIL checks of `slicegrasp log` and `slicegrasp ctl` (issue #8), run by scripts/hil-inner.sh on vcan0.
#   hil_canlog.sh BUILD_DIR SOURCE_DIR
# 1. candump -l and slicegrasp log record side by side while the mock streams and
#    `slicegrasp ctl execute` closes the fingers on the planned bottle: same frames
#    (hil_canlog_check.py same), python-can reads our file; decoded joint angles =
#    the plant's (angles); decode's CSV = the live CSV; the SVG plot exists.
# 2. replay: canplayer -I on our file, and `slicegrasp log replay --speed 2`, re-recorded.
# 3. write failure: a 64 KiB tmpfs fills up: exit 1, "No space left on device",
#    the count of frames not written; the file stays a valid log. An unwritable path.
# 4. rotation by size and by time: every frame in exactly one file, each file within its limit.
# 5. bad input: a malformed log line: exit 2 naming file:line:column.
# About 100 s in UML on a loaded machine. The 60 s full-rate capture runs alongside hil.bench (scripts/hil-inner.sh).
set -u
build=$1
src=$2
tmp=$(mktemp -d /tmp/slicegrasp-canlog.XXXXXX)
fail=0
S="$build/host_tools/slicegrasp"
CHECK="python3 $src/tests/can/hil_canlog_check.py"
note() { echo "hil_canlog: $*"; }
. "$src/tests/can/hil_wait.sh"
bad() { note "FAILED: $*"; fail=1; }

# 1. side by side with candump -l, while ctl executes a plan on the mock
( cd "$src" && "$S" plan data/bottle.obj --json "$tmp/plan.json" > /dev/null ) || bad "slicegrasp plan"
mkdir -p "$tmp/cd"
# candump with an 8 MiB receive buffer (-r; it asks with SO_RCVBUF, capped by rmem_max) like
# ours, and its drop monitor (-d): when UML stalls a small queue overflows, and every frame
# candump misses must then be one its own drop counter reports
# (rmem_max is raised for candump's start only: the mock's and the host driver's sockets must
# keep the system's cap, with which their timing was measured)
rmem=$(cat /proc/sys/net/core/rmem_max)
echo 8388608 > /proc/sys/net/core/rmem_max
( cd "$tmp/cd" && exec candump -d -r 8388608 -l vcan0 ) > "$tmp/cd.out" 2>&1 &
dump=$!
"$S" log vcan0 -o "$tmp/ours.log" --csv "$tmp/ours.csv" > "$tmp/log.out" 2> "$tmp/log.err" &
logger=$!
wait_for "$tmp/log.out" recording || bad "slicegrasp log did not start: $(cat "$tmp/log.err")"
sleep 1  # candump was started first: it is bound by now (it has no ready message)
echo "$rmem" > /proc/sys/net/core/rmem_max
# encoders at 250 Hz here: four readers of the bus (candump, the logger, ctl, the mock) share
# UML's one CPU, and a host driver that falls behind the stream sees HOME's answers too late
# (the full 2 x 1 kHz rate is recorded beside hil.bench)
( cd "$src" && exec "$build/drivers/slicegrasp-mock" --plan "$tmp/plan.json" --encoder-rate 250 ) > "$tmp/mock.out" 2>&1 &
mock=$!
sleep 1
# the mock is stopped while ctl holds the grasp: its last plant angles are the closed fingers'
timeout 30 "$S" ctl vcan0 execute "$tmp/plan.json" --hold --duration 20 > "$tmp/ctl.out" 2>&1 &
ctl=$!
i=0  # until ctl reports the settled grasp, or gives up
while ! grep -q settled "$tmp/ctl.out" && kill -0 $ctl 2>/dev/null && [ $i -lt 300 ]; do i=$((i + 1)); sleep 0.1; done
grep -q settled "$tmp/ctl.out" || bad "ctl execute did not settle: $(cat "$tmp/ctl.out"); mock: $(tail -n 5 "$tmp/mock.out")"
sleep 0.5
kill -INT $mock; wait $mock
wait $ctl
note "ctl execute: $(grep settled "$tmp/ctl.out"); after the mock stopped: $(grep -o 'hold: [a-z ]*' "$tmp/ctl.out")"
grep -q "finger 0: .* contact" "$tmp/ctl.out" || bad "ctl execute: finger 0 reports no contact: $(cat "$tmp/ctl.out")"
sleep 0.3
kill -INT $logger; wait $logger; rc_log=$?
# candump discards what is still queued in its socket when it is stopped, and on a loaded
# UML it lags behind: stop it only when its file has stopped growing (the bus is quiet now)
last=-1; i=0
while [ $i -lt 60 ]; do
  size=$(cat "$tmp"/cd/candump-*.log 2>/dev/null | wc -c)
  [ "$size" = "$last" ] && break
  last=$size; i=$((i + 1)); sleep 1
done
kill -INT $dump; wait $dump
[ $rc_log -eq 0 ] || bad "slicegrasp log exited $rc_log: $(cat "$tmp/log.err")"
cat "$tmp/log.out"
cdfile=$(ls "$tmp"/cd/candump-*.log 2>/dev/null | head -n 1)
if [ -z "$cdfile" ]; then
  bad "candump -l wrote no file"
else
  $CHECK same "$tmp/ours.log" "$cdfile" "$tmp/cd.out" || bad "our log differs from candump -l's"
fi
$CHECK angles "$tmp/ours.csv" "$tmp/mock.out" || bad "decoded angles"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['node_ids_seen']==[1], j['node_ids_seen']; \
assert j['protocol']['nodes']['1']['protocol']=='1.0'; assert j['encoder_calibration']['counts_per_rev']==16384; \
assert j['stop_reason']=='signal'; print('hil_canlog: sidecar:', j['frames_received'], 'frames,', len(j['frames']['by_id']), 'ids, start', j['start_time'])" \
  "$tmp/ours.json" || bad "sidecar fields"
if "$S" log decode "$tmp/ours.log" --csv "$tmp/dec.csv" --plot "$tmp/plot.svg" --json "$tmp/dec.json" > "$tmp/dec.out" 2>&1; then
  grep -E "^encoder|^e2e 0x024" "$tmp/dec.out"
  cmp -s "$tmp/dec.csv" "$tmp/ours.csv" || bad "decode's CSV differs from the recorder's"
  [ -s "$tmp/plot.svg" ] && grep -q "<polyline" "$tmp/plot.svg" && grep -q "motor current" "$tmp/plot.svg" \
    || bad "plot missing or empty"
  note "plot $(wc -c < "$tmp/plot.svg") bytes, $(grep -c '<polyline' "$tmp/plot.svg") series"
else
  bad "log decode: $(cat "$tmp/dec.out")"
fi
# ctl status / disable / stop against a fresh mock (DISABLED after boot)
"$build/drivers/slicegrasp-mock" --encoder-rate 250 --duration 40 > /dev/null 2>&1 &
mock=$!
sleep 0.7
timeout 5 "$S" ctl vcan0 status > "$tmp/status.out" 2>&1 || bad "ctl status: $(cat "$tmp/status.out")"
grep -q "node state DISABLED" "$tmp/status.out" || bad "ctl status shows no DISABLED node: $(cat "$tmp/status.out")"
timeout 10 "$S" ctl vcan0 status --watch --duration 1.5 > "$tmp/watch.out" 2>&1 || bad "ctl status --watch"
views=$(grep -c "node state DISABLED" "$tmp/watch.out")
clears=$(grep -o "$(printf '\033')\[2J" "$tmp/watch.out" | wc -l)
[ "$views" -ge 3 ] && [ "$clears" -ge 3 ] && note "ctl status --watch: $views refreshed views in 1.5 s" \
  || bad "ctl status --watch: $views views, $clears screen clears"
timeout 30 "$S" ctl vcan0 close > "$tmp/close.out" 2>&1 && grep -q "settled" "$tmp/close.out" \
  && grep -q "node 1 DISABLED" "$tmp/close.out" || bad "ctl close: $(cat "$tmp/close.out")"
timeout 30 "$S" ctl vcan0 open > "$tmp/open.out" 2>&1 && grep -q "node 1 DISABLED" "$tmp/open.out" \
  || bad "ctl open: $(cat "$tmp/open.out")"
note "ctl close: $(grep -m 1 '^finger 0' "$tmp/close.out"); ctl open: exit 0"
timeout 5 "$S" ctl vcan0 disable > /dev/null 2>&1 || bad "ctl disable"
timeout 5 "$S" ctl vcan0 stop > /dev/null 2>&1 || bad "ctl stop"
kill -INT $mock; wait $mock
timeout 5 "$S" ctl vcan0 status > /dev/null 2>&1 && bad "ctl status without a node exited 0"
# decode reads candump's own file too
"$S" log decode "$cdfile" > /dev/null 2>&1 || bad "log decode of candump's file"

# 2. replay: 1000 frames of the stream, by canplayer and by slicegrasp log replay
sed -n 2001,3000p "$tmp/ours.log" > "$tmp/part.log"  # 1000 frames from the stream
"$S" log vcan0 -o "$tmp/canplayer.log" > "$tmp/l2.out" 2>&1 &
logger=$!
wait_for "$tmp/l2.out" recording
canplayer -I "$tmp/part.log" || bad "canplayer -I on our file"
sleep 0.2
kill -INT $logger; wait $logger
$CHECK replay "$tmp/part.log" "$tmp/canplayer.log" 1 || bad "canplayer replay of our file"
"$S" log vcan0 -o "$tmp/replayed.log" > "$tmp/l3.out" 2>&1 &
logger=$!
wait_for "$tmp/l3.out" recording
"$S" log replay "$tmp/part.log" vcan0 --speed 2 || bad "slicegrasp log replay"
sleep 0.2
kill -INT $logger; wait $logger
$CHECK replay "$tmp/part.log" "$tmp/replayed.log" 2 || bad "slicegrasp log replay timing or frames"
# a raw DLC of 9..15 (candump -8's "_X"): replayed with its len8_dlc and recorded back
printf '(1700000000.000001) vcan0 123#0011223344556677_C\n(1700000000.001001) vcan0 12345678#R8_9\n(1700000000.002001) vcan0 123#0011223344556677\n' > "$tmp/rawdlc.log"
"$S" log vcan0 -o "$tmp/rawdlc_rec.log" > "$tmp/l4.out" 2>&1 &
logger=$!
wait_for "$tmp/l4.out" recording
"$S" log replay "$tmp/rawdlc.log" vcan0 || bad "log replay of raw-DLC frames"
sleep 0.2
kill -INT $logger; wait $logger
got=$(cut -d' ' -f3 "$tmp/rawdlc_rec.log" | tr '\n' ' ')
[ "$got" = "123#0011223344556677_C 12345678#R8_9 123#0011223344556677 " ] \
  && note "raw DLC: replayed and recorded back as $got" || bad "raw DLC round trip: recorded '$got'"

# 3. write failure: a full 64 KiB tmpfs while the mock streams at 2 kHz (about 90 KB/s)
mkdir -p "$tmp/small"
if mount -t tmpfs -o size=64k tmpfs "$tmp/small"; then
  "$build/drivers/slicegrasp-mock" --duration 6 > /dev/null 2>&1 &
  mock=$!
  sleep 0.5
  start=$(date +%s)
  timeout 10 "$S" log vcan0 -o "$tmp/small/full.log" --duration 4 > "$tmp/full.out" 2> "$tmp/full.err"
  rc=$?
  kill -INT $mock 2>/dev/null; wait $mock 2>/dev/null
  note "full disk: exit $rc after $(( $(date +%s) - start )) s: $(head -n 1 "$tmp/full.err")"
  [ $rc -eq 1 ] || bad "full disk: exit $rc, expected 1"
  grep -q "No space left on device: [0-9][0-9]* frames not written" "$tmp/full.err" || bad "full disk: message: $(cat "$tmp/full.err")"
  "$S" log decode "$tmp/small/full.log" > /dev/null 2>&1 || bad "the log left on the full disk is not a valid log"
  umount "$tmp/small"
else
  bad "cannot mount a tmpfs"
fi
"$S" log vcan0 -o /nonexistent-dir/x.log --duration 1 > /dev/null 2> "$tmp/unwritable.err"
rc=$?
[ $rc -eq 1 ] && grep -q "/nonexistent-dir/x.log: No such file or directory" "$tmp/unwritable.err" \
  || bad "unwritable path: exit $rc: $(cat "$tmp/unwritable.err")"

# 4. rotation by size and by time while the mock streams
"$build/drivers/slicegrasp-mock" --duration 6 > /dev/null 2>&1 &
mock=$!
sleep 0.7
"$S" log vcan0 -o "$tmp/rs.log" --rotate-size 20000 --duration 1.5 > /dev/null 2>&1 || bad "--rotate-size run"
"$S" log vcan0 -o "$tmp/rt.log" --rotate-time 0.5 --duration 1.7 > /dev/null 2>&1 || bad "--rotate-time run"
kill -INT $mock; wait $mock
$CHECK rotation "$tmp/rs.json" size 20000 || bad "rotation by size"
$CHECK rotation "$tmp/rt.json" time 0.5 || bad "rotation by time"

# 5. bad input
printf '(1700000000.000001) vcan0 024#00\n(1700000000.00002) vcan0 024#00\n' > "$tmp/bad.log"
"$S" log decode "$tmp/bad.log" > /dev/null 2> "$tmp/bad.err"
rc=$?
[ $rc -eq 2 ] && grep -q "bad.log:2:18: timestamp: expected exactly 6 digits" "$tmp/bad.err" \
  || bad "malformed line: exit $rc: $(cat "$tmp/bad.err")"

rm -rf "$tmp"
[ $fail -eq 0 ] && note "all passed"
exit $fail
