#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_occupancy_grid beside this script: each seed is a map_server
YAML text naming the image "i", a NUL byte, then a small PGM or PNG image (docs/grids.md).
Run it again after changing a seed; the .bin files are committed."""
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def yaml(mode="trinary", negate="0", free="0.196", extra=""):
    return (f"image: i\nmode: {mode}\nresolution: 0.05\norigin: [-1.5, 2.0, 0]\n"
            f"negate: {negate}\noccupied_thresh: 0.65\nfree_thresh: {free}\n{extra}")


def pgm5(width, height, maxval, samples):
    head = f"P5\n# CREATOR: seed\n{width} {height}\n{maxval}\n".encode()
    size = 2 if maxval > 255 else 1
    return head + b"".join(v.to_bytes(size, "big") for v in samples)


def chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))


def png(width, height, depth, color, rows, extra=b""):
    """rows: the raw scanlines, each already packed, without the filter byte."""
    raw = b"".join(b"\0" + r for r in rows)
    ihdr = struct.pack(">IIBBBBB", width, height, depth, color, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + extra +
            chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


SEEDS = {
    "trinary_p5": (yaml(), pgm5(4, 3, 255, [0, 205, 254, 255] * 3)),
    "negate_p2": (yaml(negate="true"),
                  b"P2\n# ascii\n3 2\n255\n0 205 254\n255 100 51\n"),
    "raw_p5_16bit": (yaml(mode="raw"), pgm5(3, 1, 65535, [0, 25700, 65535])),
    "scale_gray_alpha_png": (yaml(mode="scale", free="0.25"),
                             png(3, 1, 8, 4, [bytes([0, 255, 128, 254, 205, 0])])),
    "trinary_rgba16_png": (yaml(),
                           png(2, 1, 16, 6, [struct.pack(">8H", 0, 0, 0, 65535,
                                                         65535, 65535, 65535, 0)])),
    "scale_palette_trns_png": (
        yaml(mode="scale", free="0.25"),
        png(2, 2, 8, 3, [bytes([0, 1]), bytes([1, 0])],
            chunk(b"PLTE", bytes([255, 0, 0, 255, 255, 255])) + chunk(b"tRNS", bytes([255, 0])))),
    "quoted_unknown_keys_png1": (
        '--- # a comment\nimage: "i"\nresolution: \'0.1\'\norigin: [ 0 , 0 , 0 ]\n'
        'negate: 0\noccupied_thresh: 0.65\nfree_thresh: .25\nextra:\n  nested: [1, 2]\n...\n',
        png(8, 1, 1, 0, [bytes([0b10110010])])),
}

for name, (text, image) in SEEDS.items():
    with open(os.path.join(HERE, name + ".bin"), "wb") as f:
        f.write(text.encode() + b"\0" + image)
