#!/usr/bin/env python3
"""host.render.html_screenshot: plan a bundled object with --render, check the HTML
page is self-contained (no external resource), take a screenshot of it in headless
Chromium and check the picture shows the object and the best grasp.

Usage: html_screenshot.py SLICEGRASP_CLI OBJECT WORKDIR

The PNG is decoded here (zlib + PNG filters, standard library only). Checks:
  * more than 3% of the pixels differ from the page background #f4f4f4,
  * at least 1000 pixels are the object's blue shades (b > r + 60),
  * at least 100 pixels are the best grasp's red #d62728 (within 40 per channel).
Exit 0 when all hold, 1 otherwise (with the numbers).
"""
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib


def decode_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or colour not in (2, 6) or interlace != 0:
                raise ValueError("unsupported PNG (depth %d, colour %d)" % (depth, colour))
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(h):
        f = raw[i]
        line = bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[x] = (line[x] + pred) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def main(argv):
    cli, obj, work = argv[1], argv[2], argv[3]
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        print("FAIL: chromium is not installed (scripts/install-deps.sh installs it)")
        return 1
    os.makedirs(work, exist_ok=True)
    subprocess.run([cli, "plan", obj, "--best", "5", "--render", work], check=True,
                   stdout=subprocess.DEVNULL, timeout=300)
    stem = os.path.splitext(os.path.basename(obj))[0]
    page = os.path.join(work, stem + ".view.html")
    html = open(page, encoding="utf-8").read()
    external = re.findall(r'(?:src|href)\s*=|<link\b|@import|url\(', html)
    if external:
        print("FAIL: the page references external resources: %s" % external[:5])
        return 1
    png = os.path.join(work, stem + ".png")
    if os.path.exists(png):
        os.remove(png)
    subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                    "--no-first-run", "--disable-extensions", "--window-size=800,600",
                    "--user-data-dir=" + os.path.join(work, "profile"),
                    "--screenshot=" + png, "file://" + os.path.abspath(page)],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
    w, h, bpp, rows = decode_png(png)
    other = blue = red = 0
    for row in rows:
        for x in range(0, w * bpp, bpp):
            r, g, b = row[x], row[x + 1], row[x + 2]
            if (r, g, b) != (0xf4, 0xf4, 0xf4):
                other += 1
            if b > r + 60:
                blue += 1
            if abs(r - 0xd6) < 40 and abs(g - 0x27) < 40 and abs(b - 0x28) < 40:
                red += 1
    total = w * h
    print("screenshot %dx%d: %d non-background pixels (%.1f%%), %d object-blue, %d grasp-red"
          % (w, h, other, 100.0 * other / total, blue, red))
    ok = other > 0.03 * total and blue >= 1000 and red >= 100
    print("PASS" if ok else "FAIL")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
