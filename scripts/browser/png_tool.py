#!/usr/bin/python3
"""Crops, shrinks and greys a PNG screenshot of scripts/browser/check_page.py (Python standard
library only; the decoder is the checker's own).

Usage:
  scripts/browser/png_tool.py IN.png OUT.png [--crop X Y W H] [--shrink N] [--grey]

  --crop X Y W H   keep the rectangle of W x H pixels at (X, Y) (clipped to the image)
  --shrink N       average each N x N block into one pixel (a box filter; N >= 1)
  --grey           write 8-bit grey-scale (luma 0.299 R + 0.587 G + 0.114 B), as a grey-scale
                   printer would see the page
Writes an 8-bit RGB (or grey) PNG, deterministic for the same input: the same bytes every run.
"""

import argparse
import os
import struct
import sys
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_page import _png_rows  # noqa: E402  (the checker's decoder, tested by the self-test)


def read_rgb(path):
    with open(path, "rb") as f:
        data = f.read()
    rows, width, height = [], 0, 0
    for width, height, bpp, row in _png_rows(data):
        if bpp == 4:
            row = bytes(b for i, b in enumerate(row) if i % 4 != 3)
        rows.append(row)
    return width, height, rows


def write_png(path, width, height, rows, channels):
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(
            ">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    colour = 0 if channels == 1 else 2
    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, colour, 0, 0, 0))
           + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    with open(path, "wb") as f:
        f.write(png)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("input")
    p.add_argument("output")
    p.add_argument("--crop", type=int, nargs=4, metavar=("X", "Y", "W", "H"))
    p.add_argument("--shrink", type=int, default=1)
    p.add_argument("--grey", action="store_true")
    a = p.parse_args()
    width, height, rows = read_rgb(a.input)
    x, y, w, h = a.crop if a.crop else (0, 0, width, height)
    x, y = max(0, x), max(0, y)
    w, h = min(w, width - x), min(h, height - y)
    if w <= 0 or h <= 0 or a.shrink < 1:
        sys.exit("png_tool: empty crop or bad --shrink")
    rows = [r[3 * x:3 * (x + w)] for r in rows[y:y + h]]
    n = a.shrink
    ow, oh = w // n, h // n
    out = []
    for oy in range(oh):
        block = rows[oy * n:(oy + 1) * n]
        line = bytearray()
        for ox in range(ow):
            for c in range(3):
                total = sum(r[3 * (ox * n + i) + c] for r in block for i in range(n))
                line.append((total + n * n // 2) // (n * n))
        out.append(line)
    if a.grey:
        out = [bytearray((299 * r[i] + 587 * r[i + 1] + 114 * r[i + 2] + 500) // 1000
                         for i in range(0, len(r), 3)) for r in out]
    write_png(a.output, ow, oh, out, 1 if a.grey else 3)


if __name__ == "__main__":
    main()
