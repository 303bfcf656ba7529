#!/usr/bin/env python3
"""Write an OpenFOAM case as a 3-D Fluent Common Fluid Format case (.cas.h5 + .dat.h5).

There is no real 3-D CFF file with a licence to ship, so this script makes one in the layout of
the real Fluent 20.2 files in testdata/cff (room.cas.h5 / room.dat.h5):

* case file: /meshes/1 with attributes dimension, nodeCount, faceCount, cellCount, version;
  nodes/coords/1 (nodes x 3, f64, minId/maxId); faces/nodes/1/{nnodes (i16), nodes (u32, 1-based)}
  with minId/maxId on the group; faces/c0/1 (owner + 1) and faces/c1/1 (neighbour + 1, only over
  the internal faces, as Fluent leaves boundary faces out of c1); faces/zoneTopology (interior
  zone, then one zone per patch: OpenFOAM `wall` -> Fluent wall (3), other patches -> pressure-
  outlet (5)); cells/zoneTopology (one fluid zone) and cells/ctype/1 (elementType 0 = mixed,
  with cell-types); every dataset gzip-compressed in one chunk, as Fluent writes them.
* data file: /results/1/phase-1/cells/SV_DENSITY/1 (rho) and SV_YSOOT/1 (Ysoot), f32, with the
  field list in `fields`, and (flow-time . T) in /settings/Data Variables.

Faces keep OpenFOAM's order and node order (normal out of the owner = c0); cells keep
OpenFOAM's numbering, so cell i of the CFF case is cell i of the OpenFOAM case.
Needs numpy and h5py. The OpenFOAM files may be binary or ASCII, plain or gzipped.

usage: make_cff_from_foam.py CASE_DIR TIME OUT_STEM
       (writes OUT_STEM.cas.h5 and OUT_STEM.dat.h5)
"""
import gzip
import os
import re
import sys

import h5py
import numpy as np

LIBVER = os.environ.get("CFF_LIBVER", "v110")


def read(path):
    for p in (path, path + ".gz"):
        if os.path.isfile(p):
            with open(p, "rb") as f:
                data = f.read()
            return gzip.decompress(data) if data[:2] == b"\x1f\x8b" else data
    raise FileNotFoundError(path)


def header_end(data):
    m = re.search(rb"FoamFile\s*\{.*?\}", data, re.S)
    return data, m.end(), b"binary" in m.group(0), m.group(0)


def lists(data, dtype, comps):
    """Every top-level `N ( ... )` list after the header, as numpy arrays."""
    data, pos, binary, head = header_end(data)
    label = np.int64 if b"label=64" in head else np.int32
    scalar = np.float32 if b"scalar=32" in head else np.float64
    t = label if dtype == "label" else scalar
    out = []
    num = re.compile(rb"\s*(\d+)\s*\(")
    while True:
        m = num.search(data, pos)
        if not m:
            break
        n = int(m.group(1))
        start = m.end()
        if binary:
            size = np.dtype(t).itemsize * n * comps
            out.append(np.frombuffer(data[start:start + size], dtype=t).reshape(n, comps) if comps > 1
                       else np.frombuffer(data[start:start + size], dtype=t))
            pos = start + size + 1
        else:
            end = data.index(b")\n", start) if comps == 1 else None
            if comps > 1:
                body = []
                p = start
                for _ in range(n):
                    a = data.index(b"(", p)
                    b = data.index(b")", a)
                    body.append([float(x) for x in data[a + 1:b].split()])
                    p = b + 1
                out.append(np.array(body))
                pos = p
            else:
                out.append(np.array([float(x) for x in data[start:end].split()]))
                pos = end + 1
        if len(out) == (2 if dtype == "label" else 1):
            break
    return out


def boundary(path):
    data = read(path).decode()
    body = data[data.index("FoamFile"):]
    body = body[body.index("}") + 1:]
    out = []
    for m in re.finditer(r"(\w+)\s*\{([^}]*)\}", body):
        d = dict(re.findall(r"(\w+)\s+([^;]+);", m.group(2)))
        out.append((m.group(1), d["type"].strip(), int(d["nFaces"]), int(d["startFace"])))
    return out


def internal_field(path, n):
    data = read(path)
    m = re.search(rb"internalField\s+nonuniform\s+List<scalar>\s*(\d+)\s*\(", data)
    if m:
        k = int(m.group(1))
        assert k == n, (path, k, n)
        if b"binary" in data[:1000]:
            return np.frombuffer(data[m.end():m.end() + 8 * n], dtype="<f8")
        end = data.index(b")", m.end())
        return np.array([float(x) for x in data[m.end():end].split()])
    m = re.search(rb"internalField\s+uniform\s+([^;]+);", data)
    return np.full(n, float(m.group(1)))


def dataset(group, name, values, min_id=None, max_id=None):
    values = np.asarray(values)
    ds = group.create_dataset(name, data=values, compression="gzip", chunks=values.shape)
    ds.attrs["chunkDim"] = np.array([values.shape[0]], dtype=np.uint64)
    if min_id is not None:
        ds.attrs["minId"] = np.array([min_id], dtype=np.uint64)
        ds.attrs["maxId"] = np.array([max_id], dtype=np.uint64)
    return ds


def text(group, name, s):
    group.create_dataset(name, data=np.array([s.encode()], dtype=f"S{len(s) + 1}"))


def zone_topology(group, zones, fields):
    """zones: list of dicts with id, minId, maxId, zoneType, name and extra int columns."""
    group.attrs["nZones"] = np.array([len(zones)], dtype=np.uint64)
    for key in ("id", "zoneType") + tuple(k for k in zones[0] if k not in ("id", "zoneType", "minId", "maxId", "name")):
        dataset(group, key, np.array([z[key] for z in zones], dtype=np.int32))
    for key in ("minId", "maxId"):
        dataset(group, key, np.array([z[key] for z in zones], dtype=np.uint64))
    dataset(group, "dimension", np.array([3] * len(zones), dtype=np.uint64))
    text(group, "name", ";".join(z["name"] for z in zones))
    text(group, "fields", fields)


def write_case(stem, points, offsets, fpts, owner, neighbour, patches):
    """Writes STEM.cas.h5 from a face-based mesh in OpenFOAM's form (0-based ids; patches as
    (name, type, nFaces, startFace))."""
    n_faces = len(owner)
    n_int = len(neighbour)
    n_cells = int(max(owner.max(), neighbour.max() if n_int else 0)) + 1
    nnodes = np.diff(offsets).astype(np.int16)
    assert len(nnodes) == n_faces
    # Cell types for cells/ctype (Fluent: 2 tet, 4 hex, 5 pyramid, 6 wedge, 7 polyhedron).
    faces_per_cell = np.bincount(np.concatenate([owner, neighbour]), minlength=n_cells)
    ctype = np.where(faces_per_cell == 6, 4, 7).astype(np.int32)
    with h5py.File(stem + ".cas.h5", "w", libver=LIBVER) as f:
        m = f.create_group("meshes/1")
        for k, v in (("dimension", 3), ("version", 2)):
            m.attrs[k] = np.array([v], dtype=np.int32)
        for k, v in (("nodeCount", len(points)), ("faceCount", n_faces), ("cellCount", n_cells),
                     ("nodeOffset", 0), ("faceOffset", 0), ("cellOffset", 0)):
            m.attrs[k] = np.array([v], dtype=np.uint64)
        coords = m.create_group("nodes/coords")
        dataset(coords, "1", np.asarray(points, dtype=np.float64), 1, len(points))
        zone_topology(m.create_group("nodes/zoneTopology"),
                      [dict(id=1, zoneType=1, minId=1, maxId=len(points), name="nodes")], "id;zoneType;name")
        fn = m.create_group("faces/nodes/1")
        fn.attrs["minId"] = np.array([1], dtype=np.uint64)
        fn.attrs["maxId"] = np.array([n_faces], dtype=np.uint64)
        dataset(fn, "nnodes", nnodes)
        dataset(fn, "nodes", (np.asarray(fpts) + 1).astype(np.uint32))
        m.create_group("faces/c0").attrs["nSections"] = np.array([1], dtype=np.uint64)
        dataset(m["faces/c0"], "1", (np.asarray(owner) + 1).astype(np.uint32), 1, n_faces)
        m.create_group("faces/c1").attrs["nSections"] = np.array([1], dtype=np.uint64)
        dataset(m["faces/c1"], "1", (np.asarray(neighbour) + 1).astype(np.uint32), 1, n_int)
        zones = [dict(id=2, zoneType=2, minId=1, maxId=n_int, name="interior", c0=1, c1=1, faceType=0)]
        for i, (name, kind, count, start) in enumerate(patches):
            if count == 0:
                continue
            zones.append(dict(id=3 + i, zoneType=3 if kind == "wall" else 5, minId=start + 1,
                              maxId=start + count, name=name, c0=1, c1=0, faceType=0))
        zone_topology(m.create_group("faces/zoneTopology"), zones, "c0;c1;faceType;zoneType;name")
        ct = m.create_group("cells/ctype/1")
        ct.attrs["elementType"] = np.array([0], dtype=np.int16)
        ct.attrs["minId"] = np.array([1], dtype=np.uint64)
        ct.attrs["maxId"] = np.array([n_cells], dtype=np.uint64)
        dataset(ct, "cell-types", ctype)
        zone_topology(m.create_group("cells/zoneTopology"),
                      [dict(id=1, zoneType=1, minId=1, maxId=n_cells, name="fluid", cellType=0)],
                      "cellType;zoneType;name")
        s = f.create_group("settings")
        text(s, "Version", "sightline tools/make_cff_from_foam.py")
    return n_cells


def write_data(stem, time, fields):
    """Writes STEM.dat.h5 with the cell fields {name: values} at flow time TIME (s)."""
    with h5py.File(stem + ".dat.h5", "w", libver=LIBVER) as f:
        r = f.create_group("results/1")
        r.attrs["version"] = np.array([2], dtype=np.int32)
        c = f.create_group("results/1/phase-1/cells")
        for name, v in fields.items():
            g = c.create_group(name)
            g.attrs["nSections"] = np.array([1], dtype=np.uint64)
            dataset(g, "1", np.asarray(v, dtype=np.float32), 1, len(v))
        text(c, "fields", "".join(n + ";" for n in fields))
        s = f.create_group("settings")
        text(s, "Data Variables", f"((flow-time . {float(time)!r}) (time-step . 0))")


def main(case, time, stem):
    poly = os.path.join(case, "constant", "polyMesh")
    points = lists(read(os.path.join(poly, "points")), "scalar", 3)[0]
    offsets, fpts = lists(read(os.path.join(poly, "faces")), "label", 1)
    owner = lists(read(os.path.join(poly, "owner")), "label", 1)[0]
    neighbour = lists(read(os.path.join(poly, "neighbour")), "label", 1)[0]
    patches = boundary(os.path.join(poly, "boundary"))
    n_cells = write_case(stem, points, offsets, fpts, owner, neighbour, patches)
    tdir = os.path.join(case, time)
    rho = internal_field(os.path.join(tdir, "rho"), n_cells)
    ysoot = internal_field(os.path.join(tdir, "Ysoot"), n_cells)
    write_data(stem, time, {"SV_DENSITY": rho, "SV_YSOOT": ysoot})
    print(f"{stem}.cas.h5: {len(points)} nodes, {len(owner)} faces ({len(neighbour)} internal), {n_cells} cells; "
          f"{stem}.dat.h5: t = {time} s")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
