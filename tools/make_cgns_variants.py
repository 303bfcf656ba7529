#!/usr/bin/env python3
"""CGNS fixtures derived with h5py from the libcgns-written ones (tools/make_cgns_fixtures.c):

* testdata/cgns/ngon_v3.cgns, mixed_v3.cgns: ngon.cgns and mixed.cgns in the CGNS 3 layout
  (no ElementStartOffset; NGON_n/NFACE_n connectivity as [count, ids...] per element).
* testdata/cgns/series.cgns: hexa.cgns with a second cell-centred solution "Solution2" (EXT,
  Density and Ysoot doubled), BaseIterativeData TimeValues [10, 20] and ZoneIterativeData
  FlowSolutionPointers ["Solution", "Solution2"].
* testdata/bad/cgns/*.cgns: hexa.cgns (or mixed/ngon) with one thing broken each, for
  crates/input/tests/cgns_hostile.rs.

usage: make_cgns_variants.py   (run from the repository root, after make_cgns_fixtures)
"""
import os
import shutil

import h5py
import numpy as np

G = "testdata/cgns"
B = "testdata/bad/cgns"
Z = "Base/box"


def c1(s):
    return np.frombuffer(s.encode(), dtype=np.int8)


def node(parent, name, label, kind, data=None):
    g = parent.create_group(name, track_order=True)
    for k, v, n in (("name", name, 33), ("label", label, 33), ("type", kind, 3)):
        g.attrs.create(k, np.bytes_(v), dtype=h5py.string_dtype("ascii", n))
    g.attrs["flags"] = np.array([1], dtype=np.int32)
    if data is not None:
        g.create_dataset(" data", data=data)
    return g


def set_data(f, path, values):
    del f[path + "/ data"]
    f[path].create_dataset(" data", data=values)


def copy(src, dst, fn):
    shutil.copy(os.path.join(G, src), dst)
    with h5py.File(dst, "a") as f:
        fn(f)


def v3(f):
    """Drops ElementStartOffset: MIXED keeps its type tags; NGON/NFACE get counts back."""
    for name in list(f[Z]):
        sec = f[Z][name]
        if "ElementStartOffset" not in sec:
            continue
        kind = int(sec[" data"][0])
        off = sec["ElementStartOffset/ data"][()]
        conn = sec["ElementConnectivity/ data"][()]
        if kind in (22, 23):
            out = []
            for a, b in zip(off[:-1], off[1:]):
                out.append(b - a)
                out.extend(conn[a:b])
            set_data(f, f"{Z}/{name}/ElementConnectivity", np.array(out, dtype=conn.dtype))
        del sec["ElementStartOffset"]


def series(f):
    sol = f[f"{Z}/Solution"]
    s2 = node(f[Z], "Solution2", "FlowSolution_t", "MT")
    node(s2, "GridLocation", "GridLocation_t", "C1", c1("CellCenter"))
    for a in ("EXT", "Density", "Ysoot"):
        node(s2, a, "DataArray_t", "R8", 2.0 * sol[a][" data"][()])
    bid = node(f["Base"], "BaseIterativeData", "BaseIterativeData_t", "I4", np.array([2], np.int32))
    node(bid, "TimeValues", "DataArray_t", "R8", np.array([10.0, 20.0]))
    zid = node(f[Z], "ZoneIterativeData", "ZoneIterativeData_t", "MT")
    ptr = np.zeros((2, 32), dtype=np.int8)
    for i, s in enumerate(("Solution", "Solution2")):
        ptr[i, :len(s)] = c1(s)
    node(zid, "FlowSolutionPointers", "DataArray_t", "C1", ptr)


def at(path, k, v):
    def fn(f):
        d = f[path + "/ data"][()].copy()
        d.flat[k] = v
        set_data(f, path, d)
    return fn


def huge(path):
    def fn(f):
        del f[path + "/ data"]
        f[path].create_dataset(" data", shape=(1 << 31,), dtype="f8", chunks=(1 << 16,), compression="gzip")
    return fn


BAD = [
    ("zone_size_huge.cgns", "hexa.cgns", lambda f: set_data(f, Z, np.array([[1 << 40], [4], [0]], np.int64))),
    ("conn_out_of_range.cgns", "hexa.cgns", at(f"{Z}/cells/ElementConnectivity", 5, 99)),
    ("range_wrong.cgns", "hexa.cgns", at(f"{Z}/cells/ElementRange", 1, 5)),
    ("coord_nan.cgns", "hexa.cgns", at(f"{Z}/GridCoordinates/CoordinateX", 2, np.nan)),
    ("coord_missing.cgns", "hexa.cgns", lambda f: f.__delitem__(f"{Z}/GridCoordinates/CoordinateZ")),
    ("cells_count_wrong.cgns", "hexa.cgns", at(Z, 1, 5)),
    ("field_nan.cgns", "hexa.cgns", at(f"{Z}/Solution/EXT", 1, np.nan)),
    ("field_short.cgns", "hexa.cgns", lambda f: set_data(f, f"{Z}/Solution/Density", np.array([1.2, 1.2, 1.2]))),
    ("mixed_bad_type.cgns", "mixed.cgns", at(f"{Z}/cells/ElementConnectivity", 0, 99)),
    ("ngon_offsets_bad.cgns", "ngon.cgns", at(f"{Z}/faces/ElementStartOffset", 3, 2)),
    ("nface_bad_face.cgns", "ngon.cgns", at(f"{Z}/cells/ElementConnectivity", 0, 99)),
    ("structured.cgns", "hexa.cgns", lambda f: set_data(f, f"{Z}/ZoneType", c1("Structured"))),
    ("base_2d.cgns", "hexa.cgns", at("Base", 0, 2)),
    ("bc_bad_element.cgns", "hexa.cgns", at(f"{Z}/ZoneBC/walls/PointRange", 1, 30)),
    ("coords_huge.cgns", "hexa.cgns", huge(f"{Z}/GridCoordinates/CoordinateX")),
]


def main():
    os.makedirs(B, exist_ok=True)
    copy("ngon.cgns", f"{G}/ngon_v3.cgns", v3)
    copy("mixed.cgns", f"{G}/mixed_v3.cgns", v3)
    copy("hexa.cgns", f"{G}/series.cgns", series)
    for name, base, fn in BAD:
        copy(base, f"{B}/{name}", fn)
    with open(f"{B}/not_cgns.cgns", "w") as f:
        f.write("CGNS? no: plain text\n")
    print("wrote", G, "variants and", len(BAD) + 1, "files in", B)


if __name__ == "__main__":
    main()
