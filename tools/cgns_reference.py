#!/usr/bin/env python3
"""Reference numbers of a CGNS file from VTK's own reader (vtkCGNSReader, pip `vtk`).

Prints, per file, the cells, points, total cell volume and every cell array with its range:
the numbers crates/input/tests/cgns.rs checks sightline's reader against (an independent
implementation). Usage:

    /tmp/venv-vtk/bin/python tools/cgns_reference.py testdata/cgns/*.cgns
"""
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def main(path):
    r = vtk.vtkCGNSReader()
    r.SetFileName(path)
    r.UpdateInformation()
    r.EnableAllCellArrays()
    r.EnableAllBases()
    r.Update()
    it = r.GetOutput().NewIterator()
    it.InitTraversal()
    cells = points = 0
    volume = 0.0
    arrays = {}
    while not it.IsDoneWithTraversal():
        block = it.GetCurrentDataObject()
        if block.GetNumberOfCells() > 0 and block.GetCell(0).GetCellDimension() == 3:
            cells += block.GetNumberOfCells()
            points += block.GetNumberOfPoints()
            sizes = vtk.vtkCellSizeFilter()
            sizes.SetInputData(block)
            sizes.Update()
            volume += float(vtk_to_numpy(sizes.GetOutput().GetCellData().GetArray("Volume")).sum())
            cd = block.GetCellData()
            for i in range(cd.GetNumberOfArrays()):
                a = cd.GetArray(i)
                arrays.setdefault(a.GetName(), []).append(vtk_to_numpy(a).astype(np.float64))
        it.GoToNextItem()
    print(f"{path}: vtkCGNSReader {vtk.vtkVersion.GetVTKVersion()}: {cells} cells, {points} points, "
          f"volume {volume!r}")
    for name in sorted(arrays):
        v = np.concatenate(arrays[name])
        print(f"  {name}: {v.shape[0]} values, min {float(v.min())!r}, max {float(v.max())!r}, sum {float(v.sum())!r}")


if __name__ == "__main__":
    for p in sys.argv[1:]:
        main(p)
