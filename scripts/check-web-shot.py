"""Checks a screenshot of the web build: the map of the paper scenario is drawn.

usage: python3 scripts/check-web-shot.py SHOT.png

The map draws each segment kind in its colour (turns red 220,60,60; uniform blue 60,120,220; climbs
purple 150,70,200): the check counts pixels of those colours in the map's area (right of the editor,
below the plot key, above the height plot). A page that did not render, or rendered without a result, has none. Reads
the PNG with the standard library only.
"""

import struct
import sys
import zlib


def read_png(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(f"{path}: not a PNG")
    pos, idat, width, height, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, ctype = struct.unpack(">IIBB", body[:10])
            if depth != 8 or ctype not in (2, 6):
                raise SystemExit(f"{path}: only 8-bit RGB/RGBA PNGs are read (depth {depth}, type {ctype})")
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1 : (y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        rows.append(line)
        prev = line
    return width, height, bpp, rows


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    width, height, bpp, rows = read_png(sys.argv[1])
    colours = {"turn": (220, 60, 60), "uniform": (60, 120, 220), "climb": (150, 70, 200)}
    counts = {k: 0 for k in colours}
    # The map's area only: below the tab bar and the plot key (whose swatches have these colours too)
    # and above the height plot (whose line is blue as well).
    for y in range(height // 10, height // 2):
        line = rows[y]
        for x in range(width // 3, width):
            px = tuple(line[x * bpp : x * bpp + 3])
            for k, c in colours.items():
                if all(abs(p - q) <= 12 for p, q in zip(px, c)):
                    counts[k] += 1
    # The paper's turns are kilometres of red line; its climbs a few short purple stretches.
    need = {"turn": 200, "uniform": 20, "climb": 20}
    missing = [k for k, n in counts.items() if n < need[k]]
    print(f"{sys.argv[1]}: {width}x{height}, map pixels by kind: {counts}")
    if missing:
        raise SystemExit(f"the map is not drawn: too few pixels of {', '.join(missing)}")


if __name__ == "__main__":
    main()
