#!/usr/bin/env python3
"""Speed and accuracy of the paper's algorithm written in NumPy against sightline (issue 10).

Measures, on the paper case (the 0.5 m OpenFOAM room fire, 61 frames, the 240 x 160 camera of
examples/room_fire/scene.toml, alpha_m = 10 m2/g), in one run of this script:

* an independent NumPy implementation of the paper's algorithm (Wang et al., "Volume rendering of
  smoke visibility in CFD", ../shared/seed/000_abede1be532d031d.txt): a ray from the eye through
  each pixel centre of the viewport, walked in fixed steps s = half the smallest cell (the paper's
  Nyquist rule, 0.25 m here); each step takes the value of the cell holding its point (the
  "nearest point average"; on this uniform hex mesh the cell holding a point is the cell of the
  nearest centre); the walk stops at the first step point outside the fluid (a wall, the drop
  ceiling, or out of the room through a door or window); tau = s * sum(alpha_m rho_i Ysoot_i)
  (Eq. 10). The paper's fourth speed-up, "an index table ... to identify the cell indices that
  each ray passes" for a fixed camera, is built once; each frame is then a gather and a sum.
  Compute only, fields in memory: the table build once, then 61 frames; the same with the
  table kept run-length compressed, in float32, and without the table (the walk redone each
  frame; timed on 5 frames and scaled to 61);
* sightline's compute only (`cargo bench --bench room_fire`: its line `compute only: ...`,
  alpha and the ray-table product over the 61 frames, fields in memory, and the ray-table build
  from its `numbers only, table built` line) and sightline's whole run (`sightline render
  --timings`, default outputs, table built, then reused);
* accuracy: NumPy's optical depth against sightline's `method = "fixed-step"` and `"exact"`
  `optical_depth.npy` (all 61 x 160 x 240 pixels), and the same walk with sightline's end rule
  (the last step cut at the exact wall hit, from sightline's hit_distance_m.npy) against
  sightline's fixed-step.

Run from the repository root (needs numpy and vtk, e.g. the venv /work/venv-vtk; the release
binary and the bench are built with the same CARGO_TARGET_DIR):

    export CARGO_TARGET_DIR=...; cargo build --release
    /work/venv-vtk/bin/python tools/bench_paper_numpy.py

It reads ../shared/data/room_fire/openfoam_0.5m (fields, NumPy's own reader) and the cell
centres from ../shared/data/room_fire/vtk_0.5m/roomfire_t000.vtk (vtk package), and prints a
skip reason when they are absent. It prints figures and asserts nothing; docs/benchmarks.md holds
a run's output.
"""
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ beside the tools
sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_common as bc  # noqa: E402

# Each side's compute-only timing is the median of this many runs (sightline's bench repeats its
# batched products as often).
REPEATS = 3


def median_time(fn):
    """The median wall time (s) of REPEATS calls of fn."""
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return sorted(times)[len(times) // 2]


WALK_FRAMES = 5


def cell_centres(vtk_file):
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy

    r = vtk.vtkUnstructuredGridReader()
    r.SetFileName(str(vtk_file))
    r.ReadAllScalarsOn()
    r.Update()
    cc = vtk.vtkCellCenters()
    cc.SetInputConnection(r.GetOutputPort())
    cc.Update()
    centres = vtk_to_numpy(cc.GetOutput().GetPoints().GetData()).astype(np.float64)
    rho = vtk_to_numpy(r.GetOutput().GetCellData().GetArray("rho")).astype(np.float64)
    return centres, rho


class Grid:
    """Point location on the uniform hex mesh: the cell holding a point, from the cell centres."""

    def __init__(self, centres):
        xs = [np.unique(np.round(centres[:, a], 9)) for a in range(3)]
        self.h = np.array([np.diff(x).min() for x in xs])
        self.lo = np.array([x[0] for x in xs]) - 0.5 * self.h
        self.shape = tuple(len(x) for x in xs)
        ijk = np.floor((centres - self.lo) / self.h).astype(np.int64)
        self.lookup = np.full(self.shape, -1, dtype=np.int32)
        self.lookup[ijk[:, 0], ijk[:, 1], ijk[:, 2]] = np.arange(len(centres), dtype=np.int32)
        self.n = len(centres)
        # Checks of the assumption (printed): every cell got its own slot, and the centres sit
        # on the slots' centres.
        self.unique = int((self.lookup >= 0).sum()) == self.n
        self.offcentre = float(np.abs(centres - (self.lo + (ijk + 0.5) * self.h)).max())

    def cells_along(self, dirs, t):
        """Cell index of each point EYE + t_j d_i, (rays, steps); -1 outside the fluid (outside
        the mesh, or in the drop ceiling)."""
        flat = np.zeros((len(dirs), len(t)), dtype=np.int64)
        inside = np.ones(flat.shape, dtype=bool)
        stride = 1
        for a in range(3):
            i = np.floor((bc.EYE[a] - self.lo[a] + dirs[:, a, None] * t[None, :]) / self.h[a]).astype(np.int64)
            inside &= (i >= 0) & (i < self.shape[a])
            flat += i * stride
            stride *= self.shape[a]
        c = self.lookup.ravel(order="F")[np.where(inside, flat, 0)]
        return np.where(inside, c, -1)


def build_table(grid, dirs, step, max_len):
    """The paper's index table: (rays, steps) cell ids, the sentinel `grid.n` after the ray ends."""
    n_steps = int(np.ceil(max_len / step))
    t = (np.arange(n_steps) + 0.5) * step
    cells = grid.cells_along(dirs, t)
    alive = np.logical_and.accumulate(cells >= 0, axis=1)
    return np.where(alive, cells, grid.n).astype(np.int32)


def end_rule_table(grid, dirs, step, hit):
    """The same walk with sightline's end rule instead of the paper's: the last step cut at the
    ray's exact wall hit `hit` (m, per ray), each step's cell taken at its (cut) midpoint.
    Returns (cells with the sentinel `grid.n`, step lengths), both (rays, steps)."""
    n_steps = int(np.ceil(hit.max() / step))
    t0 = np.arange(n_steps) * step
    t1 = np.minimum(t0[None, :] + step, hit[:, None])
    w = np.clip(t1 - t0[None, :], 0.0, None)
    cells = np.empty(w.shape, dtype=np.int64)
    for r0 in range(0, len(dirs), 4096):  # in blocks of rays, to bound the memory
        mid = 0.5 * (t0[None, :] + t1[r0:r0 + 4096])
        pts = bc.EYE + dirs[r0:r0 + 4096, None, :] * mid[:, :, None]
        ijk = np.floor((pts - grid.lo) / grid.h).astype(np.int64)
        inside = np.all((ijk >= 0) & (ijk < np.array(grid.shape)), axis=-1)
        ijk = np.where(inside[..., None], ijk, 0)
        c = grid.lookup[ijk[..., 0], ijk[..., 1], ijk[..., 2]]
        cells[r0:r0 + 4096] = np.where(inside & (c >= 0) & (w[r0:r0 + 4096] > 0), c, grid.n)
    return cells, w


def alpha_ext(rho, ys, dtype=np.float64):
    a = np.empty(len(rho) + 1, dtype=dtype)
    a[:-1] = bc.ALPHA_M_M2_PER_KG * rho * ys
    a[-1] = 0.0
    return a


def run_length(table, sentinel):
    """The table as CSR runs: consecutive equal cells of a ray merged into (id, step count)."""
    alive = table != sentinel
    new = alive.copy()
    new[:, 1:] &= table[:, 1:] != table[:, :-1]
    run_id = np.cumsum(new.ravel()) - 1
    ids = table.ravel()[new.ravel()]
    counts = np.bincount(run_id[alive.ravel()], minlength=len(ids)).astype(np.float64)
    runs_per_ray = new.sum(axis=1)
    offsets = np.concatenate([[0], np.cumsum(runs_per_ray)[:-1]])
    return ids, counts, offsets


def diff_report(label, a, b):
    d = np.abs(a - b)
    rel = d / np.maximum(np.abs(b), 1e-12)
    big = b > 0.1
    print(f"  {label}: max |dtau| {d.max():.4f}, mean |dtau| {d.mean():.5f}, "
          f"mean tau {a.mean():.4f} vs {b.mean():.4f} ({(a.mean() / b.mean() - 1) * 100:+.2f} %), "
          f"median rel. diff where tau > 0.1: {np.median(rel[big]) * 100:.2f} %, "
          f"95th pct {np.percentile(rel[big], 95) * 100:.2f} %, "
          f"opacity max |d| {np.abs(np.exp(-a) - np.exp(-b)).max():.4f}")


def main():
    case = bc.shared_or_skip("data/room_fire/openfoam_0.5m")
    vtk_file = bc.shared_or_skip("data/room_fire/vtk_0.5m/roomfire_t000.vtk")
    vtk120 = bc.SHARED / "data/room_fire/vtk_0.5m/roomfire_t120.vtk"
    bc.sightline_or_skip()

    # --- Fields into memory (not timed as compute) ---
    t0 = time.perf_counter()
    centres, _ = cell_centres(vtk_file)
    n = len(centres)
    times = bc.foam_times(case)
    rho = [bc.read_foam_scalar(d / "rho.gz", n) for _, d in times]
    ys = [bc.read_foam_scalar(d / "Ysoot.gz", n) for _, d in times]
    t_read = time.perf_counter() - t0
    print(f"read: {n} cells, {len(times)} frames ({times[0][0]:g}..{times[-1][0]:g} s) in {t_read:.2f} s "
          "(NumPy reader; not part of compute)")
    # Cell order check: the VTK file's rho at 120 s against the OpenFOAM field read here.
    if vtk120.exists():
        _, rho120 = cell_centres(vtk120)
        k = [i for i, (t, _) in enumerate(times) if t == 120.0][0]
        print(f"cell order check: max |rho_vtk - rho_foam| at 120 s = {np.abs(rho120 - rho[k]).max():.2e} kg/m3")

    grid = Grid(centres)
    step = 0.5 * float(np.cbrt(np.prod(grid.h)))  # half the smallest cell (all cells are equal)
    print(f"grid: {grid.shape} slots of {grid.h} m, one cell per slot: {grid.unique}, "
          f"centres off the slot centres by at most {grid.offcentre:.1e} m; step s = {step} m")
    dirs = bc.pixel_directions()
    lo, hi = grid.lo, grid.lo + grid.h * np.array(grid.shape)
    max_len = float(np.linalg.norm(np.maximum(np.abs(hi - bc.EYE), np.abs(lo - bc.EYE))))

    # --- NumPy compute only ---
    t0 = time.perf_counter()
    table = build_table(grid, dirs, step, max_len)
    t_build = time.perf_counter() - t0
    alive = table != n
    print(f"NumPy index table: {table.shape[0]} rays x {table.shape[1]} steps, {int(alive.sum())} live "
          f"samples, built in {t_build:.3f} s")

    nf = len(times)
    tau_np = np.empty((nf, bc.HEIGHT, bc.WIDTH))

    def dense():
        for f in range(nf):
            a = alpha_ext(rho[f], ys[f])
            tau_np[f] = (step * a[table].sum(axis=1)).reshape(bc.HEIGHT, bc.WIDTH)

    t_dense = median_time(dense)

    ids, counts, offsets = run_length(table, n)
    w = step * counts
    last = {}

    def run_length_f64():
        for f in range(nf):
            a = alpha_ext(rho[f], ys[f])
            last["rl"] = np.add.reduceat(a[ids] * w, offsets)

    t_rl = median_time(run_length_f64)
    tau_rl = last["rl"]
    rl_last = np.abs(tau_rl.reshape(bc.HEIGHT, bc.WIDTH) - tau_np[-1]).max()

    ids32, w32 = ids.astype(np.int32), w.astype(np.float32)

    def run_length_f32():
        for f in range(nf):
            a = alpha_ext(rho[f], ys[f], np.float32)
            last["rl32"] = np.add.reduceat(a[ids32] * w32, offsets)

    t_rl32 = median_time(run_length_f32)
    tau32 = last["rl32"]
    rl32_last = np.abs(tau32.reshape(bc.HEIGHT, bc.WIDTH) - tau_np[-1]).max()

    # Without the index table: the walk redone every frame (the paper's loop before its
    # speed-up). Timed over the last WALK_FRAMES frames only (it costs a table build per frame;
    # the machine is shared) and scaled to all frames in the printout, which says so.
    t0 = time.perf_counter()
    for f in range(nf - WALK_FRAMES, nf):
        a = alpha_ext(rho[f], ys[f])
        tab = build_table(grid, dirs, step, max_len)
        tau_walk = step * a[tab].sum(axis=1)
    t_walk = (time.perf_counter() - t0) / WALK_FRAMES * nf
    walk_last = np.abs(tau_walk.reshape(bc.HEIGHT, bc.WIDTH) - tau_np[-1]).max()

    print(f"NumPy compute only, {nf} frames (fields in memory), one thread, median of {REPEATS} runs each:")
    print(f"  dense table, float64 gather + sum:     {t_dense:.3f} s ({t_dense / nf * 1e3:.2f} ms/frame) "
          f"+ table build {t_build:.3f} s = {t_dense + t_build:.3f} s")
    print(f"  run-length table ({len(ids)} runs), float64 reduceat: {t_rl:.3f} s ({t_rl / nf * 1e3:.2f} ms/frame), "
          f"same tau to {rl_last:.1e}")
    print(f"  run-length table, float32 reduceat:    {t_rl32:.3f} s ({t_rl32 / nf * 1e3:.2f} ms/frame), "
          f"same tau to {rl32_last:.1e}")
    print(f"  no table (walk every frame):           {t_walk:.3f} s ({t_walk / nf * 1e3:.1f} ms/frame, "
          f"measured on {WALK_FRAMES} frames and scaled to {nf}), "
          f"same tau to {walk_last:.1e}")
    best_np = min(t_dense, t_rl, t_rl32)

    # --- sightline compute only (the bench) ---
    out, sl_compute, _, sl_build = bc.sightline_bench()
    print("sightline, cargo bench --bench room_fire:")
    for line in out.splitlines():
        print("  " + line)

    # --- sightline whole runs (and the arrays for the accuracy check) ---
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        taus = {}
        for method in ("fixed-step", "exact"):
            scene = tmp / f"{method}.toml"
            od = tmp / f"out-{method}"
            scene.write_text(bc.room_fire_scene(case, od, method))
            for label in ("table built ", "table reused"):
                wall, st = bc.run_sightline(scene)
                print(f"sightline render ({method}, default outputs, {label}): {wall:.3f} s wall; {bc.fmt_stages(st)}")
            taus[method] = np.load(od / "optical_depth.npy").astype(np.float64)
            if method == "fixed-step":
                hit = np.load(od / "hit_distance_m.npy").astype(np.float64).ravel()

    print(f"accuracy over {tau_np.size} pixels ({nf} frames):")
    diff_report("NumPy paper vs sightline fixed-step", tau_np, taus["fixed-step"])
    diff_report("NumPy paper vs sightline exact     ", tau_np, taus["exact"])
    diff_report("sightline fixed-step vs exact      ", taus["fixed-step"], taus["exact"])
    # Where NumPy and sightline's fixed-step differ: the end of the ray. With sightline's end
    # rule (and its hit distances) the same walk gives sightline's fixed-step tau.
    cells_cut, w_cut = end_rule_table(grid, dirs, step, hit)
    worst = 0.0
    for f in range(nf):
        a = alpha_ext(rho[f], ys[f])
        tau_cut = (a[cells_cut] * w_cut).sum(axis=1).reshape(bc.HEIGHT, bc.WIDTH)
        worst = max(worst, float(np.abs(tau_cut - taus["fixed-step"][f]).max()))
    print(f"  NumPy walk with sightline's end rule (last step cut at the wall hit) vs sightline fixed-step: "
          f"max |dtau| {worst:.1e} over all frames (max tau {taus['fixed-step'].max():.1f})")
    for tt in (120.0, 240.0):
        k = [i for i, (t, _) in enumerate(times) if t == tt][0]
        print(f"  t = {tt:g} s: mean opacity NumPy {np.mean(1 - np.exp(-tau_np[k])):.4f}, "
              f"fixed-step {np.mean(1 - np.exp(-taus['fixed-step'][k])):.4f}, "
              f"exact {np.mean(1 - np.exp(-taus['exact'][k])):.4f}")

    print("ratios (target >= 10x, compute only):")
    print(f"  per-frame work, fastest NumPy variant {best_np:.3f} s / sightline {sl_compute:.4f} s "
          f"= {best_np / sl_compute:.1f}x")
    print(f"  with each side's table build, NumPy dense {t_dense + t_build:.3f} s / sightline "
          f"{sl_compute + sl_build:.3f} s = {(t_dense + t_build) / (sl_compute + sl_build):.1f}x")
    print(f"  NumPy without a table {t_walk:.3f} s / sightline with its build {sl_compute + sl_build:.3f} s "
          f"= {t_walk / (sl_compute + sl_build):.1f}x")


if __name__ == "__main__":
    main()
