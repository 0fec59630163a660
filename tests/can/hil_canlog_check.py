#!/usr/bin/env python3
"""Checks of `slicegrasp log` files against independent readers (run by hil_canlog.sh and hil-inner.sh).

  hil_canlog_check.py same OURS.log CANDUMP.log [CANDUMP.out]  frame lines agree with candump -l's
                                                      (its -d drop reports explain any it lacks); python-can reads ours
  hil_canlog_check.py angles OURS.csv MOCK.out      decoded joint angles = the plant's within 3.5 counts:
                                                      closed (its contact stops) and at the end
  hil_canlog_check.py counts OURS.json OURS.log SENT GAPS  sidecar counts = the mock's sent counts; the
                                                      file's sample-counter gaps = those in what the mock sent
  hil_canlog_check.py replay SOURCE.log RECORDED.log  (id, data) sequence replayed in order, spacing kept
  hil_canlog_check.py rotation SIDECAR.json size|time LIMIT  every frame in one file, each within the limit

The parsing here is written independently of host_tools/canlog (a regular
expression of candump's format), and python-can (Debian python3-can) is the
third reader. Exit 0 on success, 1 with a message on failure.
"""
import json
import math
import re
import sys

import can

LINE = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-F]{3}|[0-9A-F]{8})#(.*)$")
LSB = 2 * math.pi / 16384


def read(path):
    out = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            m = LINE.match(line.rstrip("\n"))
            if not m:
                sys.exit(f"{path}:{n}: not a candump -l line: {line!r}")
            out.append((int(m.group(1)) * 1000000 + int(m.group(2)), m.group(3), m.group(4), m.group(5), line))
    return out


def candump_drops(path):
    """Total of candump -d's DROPCOUNT reports ('... (total drops N)')."""
    total = 0
    for line in open(path):
        m = re.search(r"DROPCOUNT: .*\(total drops (\d+)\)", line)
        if m:
            total = int(m.group(1))
    return total


def same(ours_path, theirs_path, candump_out=None):
    ours, theirs = read(ours_path), read(theirs_path)
    if not ours:
        sys.exit("our log is empty")
    whole = ours
    key = lambda r: (r[0], r[2], r[3])
    drops = candump_drops(candump_out) if candump_out else 0
    # candump's lines must be ours in the same order, time, id and data; frames it lacks
    # must be exactly the ones its drop counter reports
    pairs, i = [], 0
    for b in theirs:
        while i < len(ours) and key(ours[i]) != key(b):
            i += 1
        if i == len(ours):
            sys.exit(f"candump line {b[4]!r} is not in our log (in order, same time, id and data)")
        pairs.append((ours[i], b))
        i += 1
    missing = len(ours) - len(theirs)
    if missing != drops:
        got = {key(b) for b in theirs}
        lacking = [i for i, a in enumerate(ours) if key(a) not in got]
        print(f"hil_canlog: candump lacks frames {lacking[0] + 1}..{lacking[-1] + 1} of our {len(ours)} "
              f"(first {ours[lacking[0]][4]!r})")
        sys.exit(f"candump has {len(theirs)} frames, ours {len(ours)}: {missing} more than candump's drop counter "
                 f"({drops}) explains")
    dt = max(abs(a[0] - b[0]) for a, b in pairs)
    identical = sum(a[4] == b[4] for a, b in pairs)
    if dt > 1000:
        sys.exit(f"timestamps differ by up to {dt} us (tolerance 1000 us)")
    # python-can's reader on our file: same ids, data, times
    msgs = list(can.CanutilsLogReader(ours_path))
    if len(msgs) != len(whole):
        sys.exit(f"python-can read {len(msgs)} messages from {ours_path}, the file has {len(whole)} lines")
    for i, (msg, r) in enumerate(zip(msgs, whole)):
        want_id = int(r[2], 16)
        want = bytes.fromhex(r[3]) if r[3] and not r[3].startswith("R") else b""
        if msg.arbitration_id != want_id or bytes(msg.data) != want or abs(msg.timestamp * 1e6 - r[0]) > 1:
            sys.exit(f"python-can frame {i + 1}: {msg} vs line {r[4]!r}")
    print(f"hil_canlog: {len(ours)} frames; candump -l: {len(theirs)} frames, {drops} dropped by its socket "
          f"(its own counter); {identical} of its lines byte-identical to ours, the same frames in the same order; "
          f"python-can read all {len(msgs)} of ours")


def angles(csv_path, mock_out):
    plant = {}
    for line in open(mock_out):
        m = re.match(r"plant_theta_f(\d) (\S+) (\S+)", line)
        if m:
            plant[int(m.group(1))] = (float(m.group(2)), float(m.group(3)))
    if len(plant) != 2:
        sys.exit(f"{mock_out}: no plant_theta lines")
    stops = {}
    for line in open(mock_out):
        m = re.match(r"finger (\d) stops: proximal (\S+) rad .*, distal (\S+) rad", line)
        if m:
            stops[int(m.group(1))] = (float(m.group(2)), float(m.group(3)))
    if len(stops) != 2:
        sys.exit(f"{mock_out}: no 'finger F stops' lines (mock run without --plan?)")
    last, most = {}, {}
    rows = 0
    with open(csv_path) as f:
        header = f.readline().strip().split(",")
        for line in f:
            r = dict(zip(header, line.strip().split(",")))
            rows += 1
            if r["joint_rad"] != "":
                k = (int(r["finger"]), int(r["joint"]))
                last[k] = float(r["joint_rad"])
                most[k] = max(most.get(k, -10.0), last[k])
    # closed on the object: the most closed decoded angle = the plant's contact (stop) angle
    for (f, j), v in sorted(most.items()):
        err = abs(v - stops[f][j]) / LSB
        print(f"hil_canlog: finger {f} joint {j}: most closed decoded {v:.6f} rad, plant's stop {stops[f][j]:.6f} rad, "
              f"{err:.2f} counts")
        if err > 3.5:
            sys.exit(f"finger {f} joint {j}: closed angle off the plant's stop by {err:.2f} counts (limit 3.5)")
    if len(last) != 4:
        sys.exit(f"{csv_path}: joint angles missing (home zeros not in the log?): {last}")
    worst = 0.0
    for (f, j), v in sorted(last.items()):
        err = abs(v - plant[f][j]) / LSB
        worst = max(worst, err)
        print(f"hil_canlog: finger {f} joint {j}: last decoded {v:.6f} rad, plant at the end {plant[f][j]:.6f} rad, "
              f"{err:.2f} counts")
        if err > 3.5:
            sys.exit(f"finger {f} joint {j}: decoded angle off the plant's by {err:.2f} counts (limit 3.5)")
    print(f"hil_canlog: {rows} CSV rows; last joint angles equal the plant's within {worst:.2f} counts")


def counts(sidecar, log, sent_spec, gaps_spec):
    side = json.load(open(sidecar))
    sent = {}
    for tok in sent_spec.replace(",", " ").split():
        k, v = tok.split("=")
        sent[k.upper().replace("0X", "0x")] = int(v)
    lines = read(log)
    by_id = side["frames"]["by_id"]
    bad = []
    for k, n in sorted(sent.items()):
        got = by_id.get(k, {}).get("frames", 0)
        in_file = sum(1 for r in lines if "0x" + r[2] == k)
        if got != n or in_file != n:
            bad.append(f"{k}: mock sent {n}, sidecar {got}, file {in_file}")
    # contiguity of every encoder sample counter, read from the file itself
    last = {}
    gaps = 0
    for r in lines:
        if r[2] in ("024", "025") and len(r[3]) == 16:
            s = int(r[3][14:16], 16)
            if r[2] in last and (s - last[r[2]]) % 256 != 1:
                gaps += 1
            last[r[2]] = s
    streams = side["sample_counter"]
    side_gaps = sum(v["gaps"] + v["repeated"] for v in streams.values())
    sent_gaps = sum(int(t.split("=")[1]) for t in gaps_spec.split())
    total = sum(sent.values())
    print(f"hil_canlog: capture: mock sent {total} frames ({', '.join(f'{k} {v}' for k, v in sorted(sent.items()))}); "
          f"sidecar frames_received {side['frames_received']}, not written {side['frames_not_written']}, "
          f"socket drops {side['socket_drops']}; encoder sample-counter gaps: in the file {gaps}, in the sidecar "
          f"{side_gaps}, in what the mock sent {sent_gaps}")
    if bad:
        sys.exit("counts differ: " + "; ".join(bad))
    if gaps != sent_gaps or side_gaps != sent_gaps or side["frames_not_written"] or side["socket_drops"]:
        sys.exit("frames lost")


def replay(src, rec):
    a, b = read(src), read(rec)
    ka = [(r[2], r[3]) for r in a]
    kb = [(r[2], r[3]) for r in b]
    if ka != kb:
        sys.exit(f"replayed sequence differs: {len(ka)} frames in the source, {len(kb)} recorded")
    span_a = (a[-1][0] - a[0][0]) / 1e6
    span_b = (b[-1][0] - b[0][0]) / 1e6
    print(f"hil_canlog: replay of {len(a)} frames: same ids and data in the same order; span {span_a:.3f} s "
          f"in the source, {span_b:.3f} s recorded")
    return span_a, span_b


def rotation(sidecar, kind, limit):
    side = json.load(open(sidecar))
    files = [f for f in side["files"] if f["kind"] == "log"]
    frames = 0
    for f in files:
        rows = read(f["path"])
        frames += len(rows)
        size = sum(len(r[4]) for r in rows)
        if size != f["bytes"] or len(rows) != f["lines"]:
            sys.exit(f"{f['path']}: {len(rows)} lines / {size} bytes, the sidecar says {f['lines']} / {f['bytes']}")
        if kind == "size" and size > limit:
            sys.exit(f"{f['path']}: {size} bytes, above the rotation size {limit}")
        if kind == "time" and rows and (rows[-1][0] - rows[0][0]) / 1e6 >= limit:
            sys.exit(f"{f['path']}: spans {(rows[-1][0] - rows[0][0]) / 1e6:.3f} s, rotation time {limit} s")
    if frames != side["frames_received"] or len(files) < 2:
        sys.exit(f"{len(files)} files with {frames} frames, {side['frames_received']} received")
    print(f"hil_canlog: rotation by {kind} {limit}: {len(files)} files, {frames} frames, all in exactly one file")


if __name__ == "__main__":
    cmd = sys.argv[1]
    if cmd == "same":
        same(sys.argv[2], sys.argv[3], sys.argv[4] if len(sys.argv) > 4 else None)
    elif cmd == "angles":
        angles(sys.argv[2], sys.argv[3])
    elif cmd == "counts":
        counts(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5])
    elif cmd == "rotation":
        rotation(sys.argv[2], sys.argv[3], float(sys.argv[4]))
    elif cmd == "replay":
        sa, sb = replay(sys.argv[2], sys.argv[3])
        speed = float(sys.argv[4]) if len(sys.argv) > 4 else 1.0
        # order and content are exact; timing is UML's: a loaded machine delays a 1 kHz sender
        # (canplayer alike), so only "never early" is judged: the spacing is kept, not squeezed
        if sb < 0.9 * sa / speed:
            sys.exit(f"replay span {sb:.3f} s, shorter than the source's {sa:.3f} s / speed {speed}")
        print(f"hil_canlog: replay at speed {speed}: span {sb:.3f} s for {sa / speed:.3f} s expected")
    else:
        sys.exit(f"unknown check {cmd}")
