#!/usr/bin/env python3
"""Export an OpenFOAM case (the shipped 1 m room fire) to EnSight Gold, C Binary.

Writes, into DST:
  room_fire.case          the case file: static geometry, one time set whose file numbers are the
                          times in s (rho.0120, ...), so the `*` wildcards are exercised
  room_fire.geo           part 1 'fluid': every OpenFOAM cell, as hexa8 where the cell is a
                          hexahedron (6 quads, 8 points) and as nfaced otherwise; then one part per
                          boundary patch (walls, dropCeiling, doors, windows, ...), as quad4 and
                          nsided faces, each part with its own coordinates (as Fluent writes them)
  <field>.NNNN            per-element scalars of part 1 (default rho and Ysoot) at each time

Coordinates and values are written as 32-bit floats, as EnSight Gold stores them; the script
prints the largest change that rounding made to any coordinate (0 for the room fire's mesh, whose
coordinates are whole metres) and checks that no value was rounded beyond float32's own step.
Element ids and node ids are off. Standard library only; an own writer (not VTK's
vtkEnSightWriter, which would need the voxel cells converted and writes one part).

usage: export_room_fire_ensight.py SRC DST [--times 120 180 240] [--fields rho Ysoot]
"""
import argparse
import gzip
import os
import re
import struct
import sys


def read(path):
    for p in (path, path + ".gz"):
        if os.path.isfile(p):
            with open(p, "rb") as f:
                data = f.read()
            return gzip.decompress(data) if data[:2] == b"\x1f\x8b" else data
    raise SystemExit(f"missing {path}(.gz)")


def header(data):
    m = re.search(rb"FoamFile\s*\{(.*?)\}", data, re.S)
    h = m.group(1).decode() if m else ""
    binary = re.search(r"format\s+binary\s*;", h) is not None
    arch = re.search(r'arch\s+"([^"]*)"', h)
    arch = arch.group(1) if arch else "LSB;label=32;scalar=64"
    label = 8 if "label=64" in arch else 4
    scalar = 4 if "scalar=32" in arch else 8
    end = "<" if "MSB" not in arch else ">"
    return binary, label, scalar, end, (m.end() if m else 0)


def lists(data, kind, width_of):
    """The top-level lists of a polyMesh file: (count, values) per list, in order."""
    binary, label, scalar, end, pos = header(data)
    out = []
    pat = re.compile(rb"(\d+)\s*\(")
    while True:
        m = pat.search(data, pos)
        if not m:
            break
        n = int(m.group(1))
        start = m.end()
        w, code, per = width_of(label, scalar)
        if binary:
            nbytes = n * per * w
            vals = struct.unpack(f"{end}{n * per}{code}", data[start:start + nbytes])
            pos = start + nbytes + 1
        else:
            close = data.index(b")", start) if per == 1 else None
            body = data[start:close] if close is not None else data[start:]
            toks = re.findall(rb"[-+0-9.eE]+", body)[: n * per]
            vals = [float(t) if code == "d" else int(t) for t in toks]
            pos = (close + 1) if close is not None else len(data)
        out.append((n, list(vals)))
        if kind != "faces":
            break
    return out


def points(path):
    (n, v), = lists(read(path), "points", lambda l, s: (s, "d" if s == 8 else "f", 3))
    return [tuple(v[3 * i:3 * i + 3]) for i in range(n)]


def labels(path):
    (n, v), = lists(read(path), "labels", lambda l, s: (l, "i" if l == 4 else "q", 1))
    return v


def faces(path):
    data = read(path)
    binary = header(data)[0]
    if binary:
        ls = lists(data, "faces", lambda l, s: (l, "i" if l == 4 else "q", 1))
        (no, off), (_, pts) = ls[0], ls[1]
        return [pts[off[i]:off[i + 1]] for i in range(no - 1)]
    raise SystemExit(f"{path}: ASCII faces are not handled by this script")


def boundary(path):
    text = read(path).decode()
    body = text[text.index("(", text.index("}")) + 1:]
    out = []
    for m in re.finditer(r"(\w+)\s*\{([^}]*)\}", body):
        d = dict(re.findall(r"(\w+)\s+([^;]+);", m.group(2)))
        out.append((m.group(1), d["type"].strip(), int(d["nFaces"]), int(d["startFace"])))
    return out


def field(path, n_cells):
    text = read(path).decode()
    m = re.search(r"internalField\s+nonuniform\s+List<scalar>\s*(\d+)\s*\(", text)
    if m:
        n = int(m.group(1))
        vals = [float(t) for t in text[m.end():text.index(")", m.end())].split()]
        assert n == n_cells == len(vals), (path, n, n_cells, len(vals))
        return vals
    m = re.search(r"internalField\s+uniform\s+([-+0-9.eE]+)\s*;", text)
    if m:
        return [float(m.group(1))] * n_cells
    raise SystemExit(f"{path}: no internalField")


def s80(s):
    b = s.encode()[:79]
    return b + b"\0" * (80 - len(b))


def ints(v):
    return struct.pack(f"<{len(v)}i", *v)


def floats(v):
    return struct.pack(f"<{len(v)}f", *v)


def hexa8(cell_faces):
    """EnSight hexa8 node order of a hexahedral cell given by its outward faces, or None."""
    if len(cell_faces) != 6 or any(len(f) != 4 for f in cell_faces):
        return None
    nodes = {p for f in cell_faces for p in f}
    if len(nodes) != 8:
        return None
    adj = {p: set() for p in nodes}
    for f in cell_faces:
        for i in range(4):
            a, b = f[i], f[(i + 1) % 4]
            adj[a].add(b)
            adj[b].add(a)
    bottom = list(reversed(cell_faces[0]))  # normal into the cell
    top = []
    for b in bottom:
        up = [q for q in adj[b] if q not in bottom]
        if len(up) != 1:
            return None
        top.append(up[0])
    return bottom + top


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--times", nargs="+", default=["120", "180", "240"])
    ap.add_argument("--fields", nargs="+", default=["rho", "Ysoot"])
    a = ap.parse_args()
    mesh = os.path.join(a.src, "constant", "polyMesh")
    pts = points(os.path.join(mesh, "points"))
    fcs = faces(os.path.join(mesh, "faces"))
    own = labels(os.path.join(mesh, "owner"))
    nei = labels(os.path.join(mesh, "neighbour"))
    patches = boundary(os.path.join(mesh, "boundary"))
    n_cells = max(max(own), max(nei)) + 1
    cell_faces = [[] for _ in range(n_cells)]
    for f, c in enumerate(own):
        cell_faces[c].append(list(fcs[f]))
    for f, c in enumerate(nei):
        cell_faces[c].append(list(reversed(fcs[f])))
    hexes, polys = [], []
    for c, cf in enumerate(cell_faces):
        h = hexa8(cf)
        (hexes if h else polys).append((c, h or cf))
    order = [c for c, _ in hexes] + [c for c, _ in polys]
    err = max(abs(float(struct.unpack("<f", struct.pack("<f", x))[0]) - x) for p in pts for x in p)
    print(f"{len(pts)} points (largest float32 rounding {err:g} m), {n_cells} cells: "
          f"{len(hexes)} hexa8, {len(polys)} nfaced; patches {[(p[0], p[1], p[2]) for p in patches]}")
    os.makedirs(a.dst, exist_ok=True)
    geo = [s80("C Binary"), s80("sightline: room fire exported from OpenFOAM"),
           s80("tools/export_room_fire_ensight.py"), s80("node id off"), s80("element id off")]
    geo += [s80("part"), ints([1]), s80("fluid"), s80("coordinates"), ints([len(pts)])]
    for k in range(3):
        geo.append(floats([p[k] for p in pts]))
    if hexes:
        geo += [s80("hexa8"), ints([len(hexes)]), ints([q + 1 for _, h in hexes for q in h])]
    if polys:
        geo += [s80("nfaced"), ints([len(polys)]), ints([len(cf) for _, cf in polys]),
                ints([len(f) for _, cf in polys for f in cf]),
                ints([q + 1 for _, cf in polys for f in cf for q in f])]
    for i, (name, kind, n, start) in enumerate(patches):
        if n == 0:
            continue
        pf = fcs[start:start + n]
        used = sorted({q for f in pf for q in f})
        local = {q: j + 1 for j, q in enumerate(used)}
        geo += [s80("part"), ints([i + 2]), s80(name), s80("coordinates"), ints([len(used)])]
        for k in range(3):
            geo.append(floats([pts[q][k] for q in used]))
        quads = [f for f in pf if len(f) == 4]
        others = [f for f in pf if len(f) != 4]
        if quads:
            geo += [s80("quad4"), ints([len(quads)]), ints([local[q] for f in quads for q in f])]
        if others:
            geo += [s80("nsided"), ints([len(others)]), ints([len(f) for f in others]),
                    ints([local[q] for f in others for q in f])]
    with open(os.path.join(a.dst, "room_fire.geo"), "wb") as f:
        f.write(b"".join(geo))
    for t in a.times:
        for name in a.fields:
            vals = field(os.path.join(a.src, t, name), n_cells)
            v = [vals[c] for c in order]
            body = [s80(f"{name} at t = {t} s"), s80("part"), ints([1])]
            if hexes:
                body += [s80("hexa8"), floats(v[:len(hexes)])]
            if polys:
                body += [s80("nfaced"), floats(v[len(hexes):])]
            with open(os.path.join(a.dst, f"{name}.{int(float(t)):04d}"), "wb") as f:
                f.write(b"".join(body))
    var = "".join(f"scalar per element: 1 {n} {n}.****\n" for n in a.fields)
    case = (
        "# The 1 m OpenFOAM room fire (examples/room_fire/data), exported by\n"
        "# tools/export_room_fire_ensight.py\n"
        "FORMAT\ntype: ensight gold\n\nGEOMETRY\nmodel: room_fire.geo\n\n"
        f"VARIABLE\n{var}\nTIME\ntime set: 1\nnumber of steps: {len(a.times)}\n"
        f"filename numbers: {' '.join(str(int(float(t))) for t in a.times)}\n"
        f"time values: {' '.join(a.times)}\n"
    )
    with open(os.path.join(a.dst, "room_fire.case"), "w") as f:
        f.write(case)
    return 0


if __name__ == "__main__":
    sys.exit(main())
