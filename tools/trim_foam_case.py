#!/usr/bin/env python3
"""Trim an OpenFOAM case to what sightline's room-fire example needs.

Copies constant/polyMesh (points, faces, owner, neighbour, boundary: verbatim, plain or .gz),
system/controlDict and the time directories whose time is a multiple of --every seconds,
keeping only the named fields (default rho and Ysoot). Each field is rewritten as gzipped
ASCII with --digits significant digits: every binary `List<scalar> N (...)` block (the internal
field and nonuniform patch values) becomes an ASCII list; everything else in the file is kept as
written, so the result is still a valid OpenFOAM case. Standard library only.

usage: trim_foam_case.py SRC DST [--every 5] [--fields rho Ysoot] [--digits 6]
"""
import argparse
import gzip
import os
import re
import shutil
import struct
import sys

LIST = re.compile(rb"List<scalar>\s*(\d+)\s*\(")
ARCH = re.compile(rb'arch\s+"([^"]*)"\s*;')


def read(path):
    with open(path, "rb") as f:
        data = f.read()
    return gzip.decompress(data) if data[:2] == b"\x1f\x8b" else data


def find(dirname, name):
    for cand in (name, name + ".gz"):
        p = os.path.join(dirname, cand)
        if os.path.isfile(p):
            return p
    return None


def arch_of(data):
    m = ARCH.search(data)
    text = m.group(1).decode() if m else "LSB;label=32;scalar=64"
    big = "MSB" in text
    width = 4 if "scalar=32" in text else 8
    return big, width


def to_ascii(data, digits):
    """Rewrites the binary scalar lists of one field file as ASCII."""
    binary = re.search(rb"format\s+binary\s*;", data[:2000]) is not None
    if not binary:
        return data
    big, width = arch_of(data)
    fmt = (">" if big else "<") + ("f" if width == 4 else "d")
    out = bytearray()
    pos = 0
    while True:
        m = LIST.search(data, pos)
        if not m:
            break
        n = int(m.group(1))
        start = m.end()
        end = start + n * width
        if end >= len(data) or data[end:end + 1] != b")":
            sys.exit(f"binary list at byte {m.start()} does not end where its count says")
        vals = struct.unpack(f"{fmt[0]}{n}{fmt[1]}", data[start:end])
        out += data[pos:m.start()]
        out += b"List<scalar>\n%d\n(\n" % n
        out += "".join(f"{v:.{digits}g}\n" for v in vals).encode()
        out += b")"
        pos = end + 1
    out += data[pos:]
    out = re.sub(rb"format\s+binary\s*;", b"format      ascii;", bytes(out), count=1)
    out = ARCH.sub(b"", out, count=1)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--every", type=float, default=5.0, help="keep times that are multiples of this (s)")
    ap.add_argument("--fields", nargs="+", default=["rho", "Ysoot"])
    ap.add_argument("--digits", type=int, default=6)
    a = ap.parse_args()
    if os.path.exists(a.dst):
        sys.exit(f"{a.dst} exists; remove it first")
    mesh_src = os.path.join(a.src, "constant", "polyMesh")
    mesh_dst = os.path.join(a.dst, "constant", "polyMesh")
    os.makedirs(mesh_dst)
    for name in ("points", "faces", "owner", "neighbour", "boundary"):
        p = find(mesh_src, name)
        if p is None:
            sys.exit(f"{mesh_src}: no {name}")
        shutil.copyfile(p, os.path.join(mesh_dst, os.path.basename(p)))
    ctl = os.path.join(a.src, "system", "controlDict")
    if os.path.isfile(ctl):
        os.makedirs(os.path.join(a.dst, "system"))
        shutil.copyfile(ctl, os.path.join(a.dst, "system", "controlDict"))
    times = []
    for d in os.listdir(a.src):
        try:
            t = float(d)
        except ValueError:
            continue
        if os.path.isdir(os.path.join(a.src, d)) and abs(t / a.every - round(t / a.every)) < 1e-9:
            times.append((t, d))
    times.sort()
    for t, d in times:
        os.makedirs(os.path.join(a.dst, d))
        for f in a.fields:
            p = find(os.path.join(a.src, d), f)
            if p is None:
                print(f"time {d}: no {f}, skipped", file=sys.stderr)
                continue
            data = to_ascii(read(p), a.digits)
            with gzip.open(os.path.join(a.dst, d, f + ".gz"), "wb", compresslevel=9) as g:
                g.write(data)
    with open(os.path.join(a.dst, "roomfire_1m.foam"), "w"):
        pass
    total = sum(os.path.getsize(os.path.join(r, f)) for r, _, fs in os.walk(a.dst) for f in fs)
    print(f"{len(times)} times, {total} bytes in {a.dst}")


if __name__ == "__main__":
    main()
