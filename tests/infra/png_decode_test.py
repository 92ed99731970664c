#!/usr/bin/python3
"""Checks the standard-library PNG decoder of scripts/browser/check_page.py (used for the screenshot's
blank test) against PNGs this test encodes itself, one per filter type (None, Sub, Up, Average,
Paeth, and a mix) and colour type (RGB, RGBA): the decoded pixels must be exactly the encoded ones,
and the background and ink share must be what the image was drawn with.
Usage: tests/infra/png_decode_test.py   (prints one line per case; exit 1 on any mismatch)"""
import os
import random
import struct
import sys
import zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../scripts/browser"))
import check_page  # noqa: E402


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def encode(width, height, bpp, rows, filters):
    raw = bytearray()
    prev = bytes(width * bpp)
    for y, row in enumerate(rows):
        kind = filters[y % len(filters)]
        out = bytearray()
        for i, v in enumerate(row):
            a = row[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            pred = [0, a, b, (a + b) >> 1, paeth(a, b, c)][kind]
            out.append((v - pred) & 255)
        raw += bytes([kind]) + out
        prev = row

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    header = struct.pack(">IIBBBBB", width, height, 8, 2 if bpp == 3 else 6, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(bytes(raw)))
            + chunk(b"IEND", b""))


def main():
    rng = random.Random(20261215)
    width, height = 67, 41
    failed = 0
    for bpp in (3, 4):
        background = bytes([250, 248, 240, 255][:bpp])
        # A background with a random blob of other pixels: every filter sees edges and noise.
        rows, ink = [], 0
        for y in range(height):
            row = bytearray(background * width)
            for x in range(width):
                if (x - 30) ** 2 + (y - 20) ** 2 < 150 or rng.random() < 0.03:
                    px = bytes(rng.randrange(256) for _ in range(bpp))
                    if px != background:
                        ink += 1
                    row[x * bpp:(x + 1) * bpp] = px
            rows.append(bytes(row))
        for name, filters in (("none", [0]), ("sub", [1]), ("up", [2]), ("average", [3]),
                              ("paeth", [4]), ("mixed", [0, 1, 2, 3, 4, 4, 2, 1])):
            png = encode(width, height, bpp, rows, filters)
            decoded = [r for _, _, _, r in check_page._png_rows(png)]
            w, h, bg, share = check_page.analyse_png(png)
            good = (decoded == rows and (w, h) == (width, height) and
                    bytes(bg[:bpp]) == background and share == ink / (width * height))
            failed += not good
            print(f"png_decode_test: {'ok' if good else 'FAIL'} - {'RGBA' if bpp == 4 else 'RGB'} "
                  f"{name}: background {bg}, ink {share:.4f} (want {ink / (width * height):.4f})")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
