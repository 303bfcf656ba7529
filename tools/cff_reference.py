#!/usr/bin/env python3
"""Reference numbers of a Fluent CFF case from VTK's own reader (vtkFLUENTCFFReader, pip `vtk`).

Prints the cell and point counts, the cell types and every cell array with its range, the
numbers crates/input/tests/cff.rs checks sightline's reader against (an independent
implementation). Usage:

    python3 -m venv /tmp/venv-vtk && /tmp/venv-vtk/bin/pip install vtk numpy
    /tmp/venv-vtk/bin/python tools/cff_reference.py ../shared/data/other_formats/vtk_data/Data/FLUENTCFF/room.cas.h5
"""
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def main(path):
    r = vtk.vtkFLUENTCFFReader()
    r.SetFileName(path)
    r.EnableAllCellArrays()
    r.Update()
    out = r.GetOutput()
    it = out.NewIterator()
    it.InitTraversal()
    cells = points = 0
    types = {}
    arrays = {}
    measure = {}
    while not it.IsDoneWithTraversal():
        block = it.GetCurrentDataObject()
        cells += block.GetNumberOfCells()
        points += block.GetNumberOfPoints()
        for c in range(block.GetNumberOfCells()):
            t = block.GetCellType(c)
            types[t] = types.get(t, 0) + 1
        sizes = vtk.vtkCellSizeFilter()
        sizes.SetInputData(block)
        sizes.Update()
        s = sizes.GetOutput().GetCellData()
        for key in ("Area", "Volume"):
            if s.GetArray(key) is not None:
                measure[key] = measure.get(key, 0.0) + float(vtk_to_numpy(s.GetArray(key)).sum())
        cd = block.GetCellData()
        for i in range(cd.GetNumberOfArrays()):
            a = cd.GetArray(i)
            v = vtk_to_numpy(a).astype(np.float64)
            arrays.setdefault(a.GetName(), []).append(v)
        it.GoToNextItem()
    print(f"blocks read by vtkFLUENTCFFReader {vtk.vtkVersion.GetVTKVersion()}")
    print(f"cells {cells}")
    print(f"points {points}")
    print("cell types " + ", ".join(f"{t}: {n}" for t, n in sorted(types.items())))
    for key, v in sorted(measure.items()):
        print(f"total cell {key.lower()} {v!r}")
    for name in sorted(arrays):
        v = np.concatenate(arrays[name])
        comps = 1 if v.ndim == 1 else v.shape[1]
        if comps == 1:
            print(f"array {name}: {v.shape[0]} values, min {float(v.min())!r}, max {float(v.max())!r}, sum {float(v.sum())!r}")
        else:
            print(f"array {name}: {v.shape[0]} tuples of {comps}")


if __name__ == "__main__":
    main(sys.argv[1])
