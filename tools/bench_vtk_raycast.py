#!/usr/bin/env python3
"""Speed of VTK's CPU volume ray caster against sightline on the paper case (issue 10).

Measures, in one run of this script, on the 0.5 m OpenFOAM room fire (61 frames) seen by the
camera of examples/room_fire/scene.toml (eye, look-at, up, the 2.4 x 1.6 m viewport 1 m ahead,
so a vertical view angle of 2 atan(0.8) = 77.32 deg, 240 x 160 pixels):

* VTK's vtkFixedPointVolumeRayCastMapper (CPU, its own threads) in an offscreen render window of
  240 x 160: per frame the new extinction field K = alpha_m rho Ysoot (1/m) is put into the
  volume, the window rendered and its pixels read back; timed per frame and in total (the
  fields are already in memory; setting up the pipeline and the first render are timed apart);
* sightline's whole run (`sightline render --timings`, default outputs, table built, then
  reused) and its compute only (`cargo bench --bench room_fire`, the line `compute only: ...`).

What VTK computes. The mapper samples the volume along each ray at a fixed distance (set to
0.25 m, half a cell, as the paper's step), looks each sample's scalar up in the opacity transfer
function, corrects the opacity for the sample distance, alpha_i = 1 - (1 - a(K_i))^(ds/u), and
composites front to back, A = 1 - prod(1 - alpha_i), in 15-bit fixed point. Here the transfer
function is a(K) = 1 - exp(-K u) with u = ScalarOpacityUnitDistance = 0.25 m (256 linear pieces
up to the largest K of the run), so prod(1 - alpha_i) = exp(-sum K_i ds): the compositing then is
Bouguer's law with fixed steps, the paper's Eq. 10, quantised. With white smoke, no shading and a
black background a pixel's value is A = 1 - exp(-tau), read back as 8 bits. VTK needs a
vtkImageData: the mesh is uniform 0.5 m hexahedra, so each cell's value goes to the grid point at
the lower corner of the cell (the mapper's nearest-neighbour sampling takes the voxel's lower
corner point, so each sample then takes the cell holding it: the paper's nearest point
average), with one more layer of points at the upper walls repeating the last cells; cropping
planes at the walls end the rays there. The drop ceiling's removed cells get K = 0 (VTK's volume
does not stop rays at solids; no ray of this view reaches it). What differs from sightline: the
fixed steps, the fixed-point arithmetic and the 8-bit opacity read back.

Run from the repository root with the vtk venv (vtk 9.7.2 with EGL offscreen; the release binary
and the bench are built with the same CARGO_TARGET_DIR):

    export CARGO_TARGET_DIR=...; cargo build --release
    /work/venv-vtk/bin/python tools/bench_vtk_raycast.py

Reads ../shared/data/room_fire/openfoam_0.5m and the cell centres from
../shared/data/room_fire/vtk_0.5m/roomfire_t000.vtk; prints a skip reason when absent. Prints
figures, asserts nothing; docs/benchmarks.md holds a run's output.
"""
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ beside the tools
sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_common as bc  # noqa: E402
from bench_paper_numpy import Grid, cell_centres  # noqa: E402

SAMPLE_M = 0.25


def main():
    case = bc.shared_or_skip("data/room_fire/openfoam_0.5m")
    vtk_file = bc.shared_or_skip("data/room_fire/vtk_0.5m/roomfire_t000.vtk")
    bc.sightline_or_skip()
    import vtk
    from vtk.util.numpy_support import numpy_to_vtk, vtk_to_numpy

    centres, _ = cell_centres(vtk_file)
    n = len(centres)
    times = bc.foam_times(case)
    ks = [bc.ALPHA_M_M2_PER_KG * bc.read_foam_scalar(d / "rho.gz", n) * bc.read_foam_scalar(d / "Ysoot.gz", n)
          for _, d in times]
    grid = Grid(centres)
    nx, ny, nz = grid.shape
    # The image's points. The mapper's nearest-neighbour sampling takes the point at the lower
    # corner of the voxel a sample falls in (measured: with points at the cell centres every
    # sample takes the cell half a cell below it in x, y and z), so point (i, j, k) sits at the
    # lower corner of cell (i, j, k) and holds its value, and one more layer at the upper walls
    # repeats the last cells; the volume then spans the room exactly. x fastest, as
    # vtkImageData orders its points.
    ijk = np.floor((centres - grid.lo) / grid.h).astype(np.int64)
    px, py, pz = nx + 1, ny + 1, nz + 1
    cell_slot = ijk[:, 0] + px * (ijk[:, 1] + py * ijk[:, 2])
    k_max = float(max(k.max() for k in ks))
    print(f"{n} cells on a {grid.shape} grid, {len(times)} frames, K up to {k_max:.3f} 1/m; "
          f"vtk {vtk.vtkVersion.GetVTKVersion()}")

    # --- Pipeline set-up (timed apart) ---
    t0 = time.perf_counter()
    values = np.zeros(px * py * pz, dtype=np.float32)
    cube = values.reshape(pz, py, px)  # a view: [z, y, x]
    image = vtk.vtkImageData()
    image.SetDimensions(px, py, pz)
    image.SetOrigin(*grid.lo)
    image.SetSpacing(*grid.h)
    arr = numpy_to_vtk(values, deep=0)
    arr.SetName("K")
    image.GetPointData().SetScalars(arr)

    opacity = vtk.vtkPiecewiseFunction()
    for k in np.linspace(0.0, k_max, 257):
        opacity.AddPoint(float(k), float(1.0 - np.exp(-k * SAMPLE_M)))
    colour = vtk.vtkColorTransferFunction()
    colour.AddRGBPoint(0.0, 1.0, 1.0, 1.0)
    colour.AddRGBPoint(k_max, 1.0, 1.0, 1.0)
    prop = vtk.vtkVolumeProperty()
    prop.SetScalarOpacity(opacity)
    prop.SetColor(colour)
    prop.SetScalarOpacityUnitDistance(SAMPLE_M)
    prop.SetInterpolationTypeToNearest()
    prop.ShadeOff()

    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(image)
    mapper.SetSampleDistance(SAMPLE_M)
    mapper.SetInteractiveSampleDistance(SAMPLE_M)
    mapper.AutoAdjustSampleDistancesOff()
    mapper.LockSampleDistanceToInputSpacingOff()
    mapper.SetImageSampleDistance(1.0)
    lo, hi = grid.lo, grid.lo + grid.h * np.array(grid.shape)
    mapper.CroppingOn()
    mapper.SetCroppingRegionPlanes(lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])
    mapper.SetCroppingRegionFlagsToSubVolume()
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    ren = vtk.vtkRenderer()
    ren.SetBackground(0.0, 0.0, 0.0)
    ren.AddVolume(volume)
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(bc.WIDTH, bc.HEIGHT)
    win.AddRenderer(ren)
    cam = ren.GetActiveCamera()
    cam.SetPosition(*bc.EYE)
    cam.SetFocalPoint(*bc.LOOK_AT)
    cam.SetViewUp(*bc.UP)
    cam.SetViewAngle(float(np.degrees(2.0 * np.arctan(0.5 * bc.VIEWPORT_HEIGHT_M / bc.VIEWPORT_DISTANCE_M))))
    cam.SetClippingRange(0.01, 100.0)
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.SetInputBufferTypeToRGB()
    grab.ReadFrontBufferOff()

    def render(k):
        values[:] = 0.0
        values[cell_slot] = k
        # The upper layers repeat the last cells.
        cube[-1] = cube[-2]
        cube[:, -1] = cube[:, -2]
        cube[:, :, -1] = cube[:, :, -2]
        arr.Modified()
        image.Modified()
        win.Render()
        grab.Modified()
        grab.Update()
        rgb = vtk_to_numpy(grab.GetOutput().GetPointData().GetScalars())
        # Rows from the bottom in VTK; row 0 at the top as sightline's.
        return rgb[:, 0].reshape(bc.HEIGHT, bc.WIDTH)[::-1].astype(np.float64) / 255.0

    render(ks[0])
    t_setup = time.perf_counter() - t0
    print(f"VTK set-up and first render: {t_setup:.3f} s ({win.GetClassName()}, "
          f"{mapper.GetNumberOfThreads()} mapper threads)")

    # --- The 61 frames ---
    opac = np.empty((len(times), bc.HEIGHT, bc.WIDTH))
    per = []
    t_all = time.perf_counter()
    for f, k in enumerate(ks):
        t = time.perf_counter()
        opac[f] = render(k)
        per.append(time.perf_counter() - t)
    t_vtk = time.perf_counter() - t_all
    per = np.array(per)
    print(f"VTK ray caster, {len(times)} frames: {t_vtk:.3f} s total; per frame mean {per.mean() * 1e3:.1f} ms, "
          f"median {np.median(per) * 1e3:.1f} ms, min {per.min() * 1e3:.1f} ms, max {per.max() * 1e3:.1f} ms")
    print("  per frame (ms): " + " ".join(f"{p * 1e3:.0f}" for p in per))

    # --- sightline, same run ---
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        scene = tmp / "exact.toml"
        od = tmp / "out"
        scene.write_text(bc.room_fire_scene(case, od, "exact"))
        walls = {}
        for label in ("table built", "table reused"):
            wall, st = bc.run_sightline(scene)
            walls[label] = (wall, st)
            print(f"sightline render (exact, default outputs, {label}): {wall:.3f} s wall; {bc.fmt_stages(st)}")
        tau = np.load(od / "optical_depth.npy").astype(np.float64)
        hit = np.load(od / "hit_distance_m.npy").astype(np.float64)
    out, sl_compute, frames, sl_build = bc.sightline_bench()
    line = [ln for ln in out.splitlines() if ln.startswith("compute only")]
    print(f"sightline compute only (cargo bench --bench room_fire): {line[0] if line else 'not found'}")

    # --- Accuracy of VTK's image against sightline's exact opacity ---
    o_sl = 1.0 - np.exp(-tau)
    d = np.abs(opac - o_sl)
    print(f"opacity, VTK vs sightline exact over {d.size} pixels: max |d| {d.max():.3f}, mean |d| {d.mean():.4f}, "
          f"95th pct {np.percentile(d, 95):.3f}")
    # Rays that end on the drop ceiling (sightline stops them; VTK goes on behind it): their
    # hit is nearer than the room's box.
    d_ray = bc.pixel_directions()
    with np.errstate(divide="ignore"):
        t_box = np.min(np.where(d_ray > 0, (hi - bc.EYE) / d_ray, (lo - bc.EYE) / d_ray), axis=1)
    open_ray = (hit.ravel() > t_box - 1e-3).reshape(bc.HEIGHT, bc.WIDTH)
    do = d[:, open_ray]
    if open_ray.all():
        print("  no ray of this view ends on the drop ceiling (where VTK would go on)")
    else:
        print(f"  without the {int((~open_ray).sum())} rays that end on the drop ceiling: max |d| {do.max():.3f}, "
              f"mean |d| {do.mean():.4f}, 95th pct {np.percentile(do, 95):.3f}")
    for tt in (120.0, 240.0, 300.0):
        k = [i for i, (t, _) in enumerate(times) if t == tt][0]
        print(f"  t = {tt:g} s: mean opacity VTK {opac[k].mean():.4f}, sightline exact {o_sl[k].mean():.4f}")

    reused = walls["table reused"][1].get("total", walls["table reused"][0])
    print("ratios (target >= 10x):")
    print(f"  VTK {t_vtk:.3f} s / sightline whole run, table reused, {reused:.3f} s = {t_vtk / reused:.1f}x")
    built = walls["table built"][1].get("total", walls["table built"][0])
    print(f"  VTK {t_vtk:.3f} s / sightline whole run, table built, {built:.3f} s = {t_vtk / built:.1f}x")
    print(f"  VTK {t_vtk:.3f} s / sightline compute only {sl_compute:.4f} s = {t_vtk / sl_compute:.0f}x "
          f"(with its table build {sl_build:.3f} s: {t_vtk / (sl_compute + sl_build):.1f}x)")


if __name__ == "__main__":
    main()
