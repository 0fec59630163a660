#!/usr/bin/env python3
"""An independent peer for the mock gripper: python-can (Debian python3-can) with
its own CRC-8 SAE J1850 and frame layouts written from docs/can.md, sharing no
code with the C codec. Enables the node, commands finger 0 to close 3 mm of
tendon, and checks that the encoder frames are E2E-valid and show the motion.
Exit 0 on success, 1 with a message otherwise."""
import struct
import sys
import time

import can

NODE = 1


def crc8_j1850(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def protect(can_id, payload):
    """payload[0] is the CRC slot, payload[1] low nibble the alive counter."""
    body = bytes([can_id & 0xFF, can_id >> 8]) + bytes(payload[1:])
    return bytes([crc8_j1850(body)]) + bytes(payload[1:])


def valid(msg, crc_byte=0):
    d = bytes(msg.data)
    body = bytes([msg.arbitration_id & 0xFF, msg.arbitration_id >> 8]) + d[:crc_byte] + d[crc_byte + 1:]
    return crc8_j1850(body) == d[crc_byte]


def fail(why):
    print("hil_peer: FAILED:", why)
    sys.exit(1)


assert crc8_j1850(b"123456789") == 0x4B
ID = lambda cmd: NODE << 5 | cmd
# kernel filters: only VERSION, the node heartbeat and finger 0's encoders reach Python
bus = can.interface.Bus(channel="vcan0", interface="socketcan",
                        can_filters=[{"can_id": ID(c), "can_mask": 0x7FF, "extended": False}
                                     for c in (0x0F, 0x07, 0x04)])
alive = {}
last_hb = [0.0]


def send(cmd, payload):
    a = alive.get(cmd, 0)
    alive[cmd] = (a + 1) & 0xF
    p = bytearray(payload)
    p[1] = (p[1] & 0xF0) | a
    bus.send(can.Message(arbitration_id=ID(cmd), data=protect(ID(cmd), p), is_extended_id=False))


def host_heartbeat():
    """Every 50 ms while enabled, so the node's 0.25 s watchdog never trips."""
    if enabled[0] and time.time() - last_hb[0] >= 0.05:
        last_hb[0] = time.time()
        send(0x08, [0, 0, 1])


enabled = [False]


def recv_until(pred, timeout):
    end = time.time() + timeout
    while time.time() < end:
        host_heartbeat()
        m = bus.recv(timeout=0.02)
        if m is not None and pred(m):
            return m
    return None


# version request (no E2E): protocol 1.x, node id 1
bus.send(can.Message(arbitration_id=ID(0x0E), data=b"", is_extended_id=False))
v = recv_until(lambda m: m.arbitration_id == ID(0x0F), 3)
if v is None:
    fail("no VERSION answer")
if v.data[0] != 1 or v.data[6] != NODE:
    fail("VERSION %s" % bytes(v.data).hex())
# heartbeat: E2E valid, state DISABLED (1)
hb = recv_until(lambda m: m.arbitration_id == ID(0x07), 3)
if hb is None or not valid(hb):
    fail("no valid node heartbeat")
if hb.data[2] != 1:
    fail("node state %d, expected DISABLED" % hb.data[2])
# HOME, then ENABLE; keep the watchdog fed with host heartbeats
send(0x00, [0, 0, 5, 0])
time.sleep(0.05)
send(0x00, [0, 0, 1, 0])
enabled[0] = True
host_heartbeat()
hb = recv_until(lambda m: m.arbitration_id == ID(0x07) and valid(m) and m.data[2] == 2, 3)
if hb is None:
    fail("node did not report ENABLED")
first = recv_until(lambda m: m.arbitration_id == ID(0x04), 2)
if first is None or not valid(first):
    fail("no valid encoder frame of finger 0")
start = struct.unpack_from("<H", bytes(first.data), 2)[0]
# tendon finger 0: POSITION 3 mm (3000 um), max velocity 0.05 m/s (5000), max tension 20 N (2000)
seen = 0
bad = 0
moved = 0
end = time.time() + 3.0
next_cmd = 0
while time.time() < end:
    if time.time() >= next_cmd:
        send(0x02, [0, 1 << 4] + list(struct.pack("<hHH", 3000, 5000, 2000)))
        next_cmd = time.time() + 0.02
    host_heartbeat()
    m = bus.recv(timeout=0.01)
    if m is None or m.arbitration_id != ID(0x04):
        continue
    seen += 1
    if not valid(m):
        bad += 1
        continue
    raw = struct.unpack_from("<H", bytes(m.data), 2)[0]
    d = (raw - start + 8192) % 16384 - 8192
    moved = max(moved, d)
send(0x00, [0, 0, 2, 0])  # DISABLE
# 3 mm of tendon on r1 = 8 mm is 0.375 rad = 978 counts
print("hil_peer: encoder frames %d, bad CRC %d, proximal moved %d counts (expected ~978)" % (seen, bad, moved))
if seen < 50 or bad:
    fail("encoder stream")
if not 900 <= moved <= 1060:
    fail("finger 0 proximal moved %d counts" % moved)
print("hil_peer: ok")
