#!/usr/bin/env python3
"""Small Fluent CFF fixtures for sightline's tests: a 3-D box and hostile variants of it.

* testdata/cff/box.cas.h5 + box.dat.h5: 4 x 1 x 1 unit hexahedra along x (x = 0..4 m, y, z =
  0..1 m), patches `walls` (wall) and `ends` (the faces at x = 0 and x = 4, pressure-outlet);
  fields SV_DENSITY = 1.2 kg/m3, SV_YSOOT = 0.01 * (i + 1) for cell i, SV_EXT (an extinction
  coefficient, 1/m) = 0.5 * (i + 1), and the 3-component SV_VEL; flow time 42 s. A ray along x
  through the whole box has tau = sum of SV_EXT = 5 /m * 1 m: the analytic truth of the tests.
* testdata/bad/cff/*.h5: the box with one thing broken each (see BAD below), for the hostile
  input tests (crates/input/tests/cff_hostile.rs).

Written with h5py in the layout of the real Fluent files (tools/make_cff_from_foam.py).
usage: make_cff_fixtures.py   (run from the repository root)
"""
import os
import shutil
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from make_cff_from_foam import write_case, write_data  # noqa: E402

N = 4


def box():
    pts = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in range(N + 1)]
    idx = {p: i for i, p in enumerate(pts)}
    faces, owner, neighbour = [], [], []

    def quad(a, b, c, d):
        return [idx[a], idx[b], idx[c], idx[d]]

    for i in range(N - 1):  # internal faces x = i + 1, normal +x out of cell i
        x = i + 1
        faces.append(quad((x, 0, 0), (x, 1, 0), (x, 1, 1), (x, 0, 1)))
        owner.append(i)
        neighbour.append(i + 1)
    walls = []
    for i in range(N):
        walls.append((quad((i, 0, 0), (i + 1, 0, 0), (i + 1, 0, 1), (i, 0, 1)), i))  # y = 0
        walls.append((quad((i, 1, 0), (i, 1, 1), (i + 1, 1, 1), (i + 1, 1, 0)), i))  # y = 1
        walls.append((quad((i, 0, 0), (i, 1, 0), (i + 1, 1, 0), (i + 1, 0, 0)), i))  # z = 0
        walls.append((quad((i, 0, 1), (i + 1, 0, 1), (i + 1, 1, 1), (i, 1, 1)), i))  # z = 1
    ends = [(quad((0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0)), 0),
            (quad((N, 0, 0), (N, 1, 0), (N, 1, 1), (N, 0, 1)), N - 1)]
    start_w = len(faces)
    for f, c in walls + ends:
        faces.append(f)
        owner.append(c)
    offsets = np.cumsum([0] + [len(f) for f in faces])
    patches = [("walls", "wall", len(walls), start_w), ("ends", "patch", len(ends), start_w + len(walls))]
    return (np.array(pts, float), offsets, np.concatenate(faces), np.array(owner), np.array(neighbour), patches)


FIELDS = {
    "SV_DENSITY": [1.2] * N,
    "SV_YSOOT": [0.01 * (i + 1) for i in range(N)],
    "SV_EXT": [0.5 * (i + 1) for i in range(N)],
}


def good(stem):
    write_case(stem, *box())
    write_data(stem, 42.0, FIELDS)
    with h5py.File(stem + ".dat.h5", "a") as f:
        g = f["results/1/phase-1/cells"].create_group("SV_VEL")
        d = g.create_dataset("1", data=np.arange(3 * N, dtype=np.float32).reshape(N, 3))
        d.attrs["minId"] = np.array([1], dtype=np.uint64)
        d.attrs["maxId"] = np.array([N], dtype=np.uint64)


def edit(src, dst, fn):
    shutil.copy(src, dst)
    with h5py.File(dst, "a") as f:
        fn(f)


def set_attr(path, name, value, dtype=np.uint64):
    def fn(f):
        f[path].attrs[name] = np.array([value], dtype=dtype)
    return fn


def replace(path, values, keep_attrs=True):
    def fn(f):
        attrs = dict(f[path].attrs) if keep_attrs else {}
        del f[path]
        d = f.create_dataset(path, data=values)
        for k, v in attrs.items():
            d.attrs[k] = v
    return fn


def modify(path, fn_values):
    """Rewrites a dataset with fn_values(its values), keeping its attributes."""
    def fn(f):
        values = fn_values(f[path][()])
        replace(path, values)(f)
    return fn


def at(k, v):
    def fn(a):
        a = a.copy()
        a.flat[k] = v
        return a
    return fn


def delete(path):
    def fn(f):
        del f[path]
    return fn


def huge(path, dtype):
    """A chunked, compressed dataset of 2^31 values of which no chunk is written."""
    def fn(f):
        attrs = dict(f[path].attrs)
        del f[path]
        d = f.create_dataset(path, shape=(1 << 31,), dtype=dtype, chunks=(1 << 16,), compression="gzip")
        for k, v in attrs.items():
            d.attrs[k] = v
    return fn


C = "meshes/1"
D = "results/1/phase-1/cells"
# (file, based on, edit): the tests say which error each must give.
BAD = [
    ("node_count_huge.cas.h5", "cas", set_attr(C, "nodeCount", 1 << 40)),
    ("cell_count_small.cas.h5", "cas", set_attr(C, "cellCount", 3)),
    ("dimension_4.cas.h5", "cas", set_attr(C, "dimension", 4, np.int32)),
    ("c0_out_of_range.cas.h5", "cas", modify(f"{C}/faces/c0/1", at(3, 99))),
    ("node_nan.cas.h5", "cas", modify(f"{C}/nodes/coords/1", at(4, np.nan))),
    ("nnodes_wrong.cas.h5", "cas", modify(f"{C}/faces/nodes/1/nnodes", at(20, 5))),
    ("c0_missing.cas.h5", "cas", delete(f"{C}/faces/c0")),
    ("zones_overlap.cas.h5", "cas", modify(f"{C}/faces/zoneTopology/minId", at(1, 3))),
    ("interior_one_sided.cas.h5", "cas", lambda f: (modify(f"{C}/faces/zoneTopology/maxId", at(0, 4))(f),
                                                    modify(f"{C}/faces/zoneTopology/minId", at(1, 5))(f))),
    ("coords_huge.cas.h5", "cas", huge(f"{C}/nodes/coords/1", "f8")),
    ("density_nan.dat.h5", "dat", replace(f"{D}/SV_DENSITY/1", np.array([1.2, np.nan, 1.2, 1.2], np.float32))),
    ("density_short.dat.h5", "dat", replace(f"{D}/SV_DENSITY/1", np.array([1.2, 1.2, 1.2], np.float32))),
    ("density_huge.dat.h5", "dat", huge(f"{D}/SV_DENSITY/1", "f4")),
    ("ysoot_missing.dat.h5", "dat", delete(f"{D}/SV_YSOOT")),
    ("no_results.dat.h5", "dat", delete("results")),
]


def main():
    os.makedirs("testdata/cff", exist_ok=True)
    os.makedirs("testdata/bad/cff", exist_ok=True)
    good("testdata/cff/box")
    for name, base, fn in BAD:
        edit(f"testdata/cff/box.{base}.h5", f"testdata/bad/cff/{name}", fn)
    with open("testdata/bad/cff/not_hdf5.cas.h5", "w") as f:
        f.write("(0 \"this is a Fluent text mesh, not HDF5\")\n")
    print("wrote testdata/cff/box.{cas,dat}.h5 and", len(BAD) + 1, "files in testdata/bad/cff")


if __name__ == "__main__":
    main()
