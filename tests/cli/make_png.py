#!/usr/bin/python3
"""Writes small test PNGs with the standard library only (no PyPI).

usage: make_png.py KIND PATH
  dare      500x500 8-bit gray DARE-style map: wall border, one room, a 25x25 start marker
  nomarker  the same without the marker
  rgb       a 500x500 8-bit RGB image
  tiny      a 3x3 8-bit gray image
"""
import struct
import sys
import zlib


def write_png(path, width, height, colour_type, rows):
    def chunk(tag, data):
        body = tag + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, colour_type, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw)))
        f.write(chunk(b"IEND", b""))


def dare(marker):
    size = 500
    rows = []
    for y in range(size):
        row = []
        for x in range(size):
            v = 127
            if 100 <= x < 400 and 100 <= y < 400:
                v = 195
            if marker and 225 <= x < 250 and 225 <= y < 250:
                v = 208
            row.append(v)
        rows.append(row)
    return rows


def main():
    kind, path = sys.argv[1], sys.argv[2]
    if kind == "dare":
        write_png(path, 500, 500, 0, dare(True))
    elif kind == "nomarker":
        write_png(path, 500, 500, 0, dare(False))
    elif kind == "rgb":
        write_png(path, 500, 500, 2, [[195, 195, 195] * 500 for _ in range(500)])
    elif kind == "tiny":
        write_png(path, 3, 3, 0, [[195] * 3 for _ in range(3)])
    else:
        sys.exit("unknown kind " + kind)


if __name__ == "__main__":
    main()
