#!/usr/bin/env python3
"""Reference numbers for sightline's EnSight Gold reader, from VTK's own readers.

For each EnSight case given, reads it with vtkGenericEnSightReader (which dispatches to
vtkEnSightGoldReader / vtkEnSightGoldBinaryReader) at each time step asked for, and prints, per
part (block of the output multiblock): its name, point and cell counts, the count of each VTK
cell type, and for every point and cell array its component count, tuple count and range over
all components (min, max). The numbers are what crates/input/tests/ensight_real.rs checks
sightline's `ensight::inspect_at` against; that test cites this script as their source.

usage: ensight_vtk_reference.py CASE [CASE ...] [--steps 0 1]
needs: pip install vtk numpy   (VTK 9.x)
"""
import argparse
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def blocks(mb):
    it = mb.NewIterator()
    it.UnRegister(None)
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        name = it.GetCurrentMetaData().Get(vtk.vtkCompositeDataSet.NAME())
        yield name, it.GetCurrentDataObject()
        it.GoToNextItem()


def arrays(data):
    out = []
    for i in range(data.GetNumberOfArrays()):
        a = data.GetArray(i)
        if a is None:
            continue
        v = vtk_to_numpy(a).astype(np.float64).reshape(a.GetNumberOfTuples(), -1)
        lo, hi = (float(np.nanmin(v)), float(np.nanmax(v))) if v.size else (float("nan"),) * 2
        out.append((a.GetName(), a.GetNumberOfComponents(), a.GetNumberOfTuples(), lo, hi))
    return out


def report(case, step):
    r = vtk.vtkGenericEnSightReader()
    r.SetCaseFileName(case)
    r.ReadAllVariablesOn()
    r.UpdateInformation()
    times = r.GetTimeSets()
    tvals = []
    if times is not None and times.GetNumberOfItems() > 0:
        t = times.GetItem(0)
        tvals = [t.GetValue(i) for i in range(t.GetNumberOfTuples())]
    if tvals:
        t = tvals[min(step, len(tvals) - 1)]
        r.SetTimeValue(t)
    r.Update()
    print(f"case {case} step {step} times {tvals}")
    for name, ds in blocks(r.GetOutput()):
        types = {}
        for c in range(ds.GetNumberOfCells()):
            k = ds.GetCellType(c)
            types[k] = types.get(k, 0) + 1
        print(f"  part '{name}': {ds.GetNumberOfPoints()} points, {ds.GetNumberOfCells()} cells, types {dict(sorted(types.items()))}")
        b = [0.0] * 6
        ds.GetBounds(b)
        print(f"    bounds {b}")
        for where, data in (("point", ds.GetPointData()), ("cell", ds.GetCellData())):
            for n, comps, tuples, lo, hi in arrays(data):
                print(f"    {where} array '{n}': {comps} comps, {tuples} tuples, range {lo!r} .. {hi!r}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cases", nargs="+")
    ap.add_argument("--steps", nargs="+", type=int, default=[0])
    a = ap.parse_args()
    print(f"VTK {vtk.vtkVersion.GetVTKVersion()}")
    for c in a.cases:
        for s in a.steps:
            report(c, s)
    return 0


if __name__ == "__main__":
    sys.exit(main())
