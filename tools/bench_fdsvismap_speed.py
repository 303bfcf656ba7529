#!/usr/bin/env python3
"""Speed of fdsvismap 0.3.3 against sightline on fdsvismap's room-fire example (issue 10).

Both read the same 2-D SOOT EXTINCTION COEFFICIENT planes (SLCC PBZ = 2.0 m, the cell layer
2.0-2.1 m, 8 meshes) of ../shared/data/fds_real/fdsvismap_room_fire and compute, for each of the
151 frames (0-180 s) and each of the example's three signs, the floor map "is the sign visible
from here?" on the 0.1 m cells of the 20 x 10 m floor (200 x 100 points), with the view-angle rule
(visible iff cos(theta) * min(C / K_mean, 30 m) >= distance, C = 3) and the FDS obstructions as
solids. The example's "visual obstruction" (the closed door, x 8-8.8, y 4.6-4.8 m) is left out
on both sides: a sightline scene file cannot add a solid the case does not have (the accuracy
comparison, tools/fdsvismap_compare.py with examples/fdsvismap_sightline.rs, adds it in code).

Timed, in one run of this script, on the same machine:

* fdsvismap: VisMap().read_fds_data(...) + set_time_points(all 151 slice times) + add_sign x 3 +
  compute_all(view_angle=True), from a fresh copy of the files it reads (the copy is not timed;
  fdsreader writes its cache beside the data) and again in the same copy (fdsreader's cache
  then warm);
* sightline: `sightline render SCENE --timings` (release binary), the whole run (read, ray
  tables, frames, figures, the run folder), with default outputs (per-frame map PNGs,
  map_<name>.npy, maps.csv, report, run.json) and with numbers only (no images, no animation);
  each first with the ray tables built, then rerun with them reused.

As a check that both did the same work it prints each sign's visible share of the floor at 60,
120 and 180 s from both (fdsvismap: share of its 200 x 100 cells; sightline: maps.csv).

Run from the repository root with the fdsvismap venv (the release binary built with the same
CARGO_TARGET_DIR):

    export CARGO_TARGET_DIR=...; cargo build --release
    /work/venv-fdsvismap/bin/python tools/bench_fdsvismap_speed.py

Prints a skip reason when the data, fdsvismap or the binary is absent. Prints figures, asserts
nothing; docs/benchmarks.md holds a run's output.
"""
import csv
import logging
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ beside the tools
sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_common as bc  # noqa: E402

# fdsvismap's example signs: id, x, y (m), alpha (degrees clockwise from +y).
SIGNS = [(1, 8.4, 4.8, 0.0), (2, 9.8, 4.0, 270.0), (3, 17.0, 10.0, 180.0)]
EYE_Z = 2.05  # the layer's centre, where fdsvismap takes the obstructions
CHECK_TIMES = (60.0, 120.0, 180.0)


def scene_text(smv, out_dir, lean):
    lines = [
        "[data]",
        f'path = "{smv}"',
        'source = "slice2d"',
        'quantity = "SOOT EXTINCTION COEFFICIENT"',
        "[output]",
        f'dir = "{out_dir}"',
    ]
    if lean:
        lines += ["images = false", 'animation = "none"']
    for sid, x, y, alpha in SIGNS:
        a = np.radians(alpha)
        nx, ny = round(float(np.sin(a)), 12), round(float(np.cos(a)), 12)
        lines += [
            "[[sign]]",
            f'name = "sign {sid}"',
            f"centre = [{x}, {y}, {EYE_Z}]",
            "width_m = 0.1",
            "height_m = 0.1",
            f"width_direction = [{ny}, {-nx}, 0.0]",
            f"normal = [{nx}, {ny}, 0.0]",
            "max_distance_m = 30.0",
            "visibility_factor = 3.0",
        ]
    for sid, *_ in SIGNS:
        lines += [
            "[[map]]",
            f'name = "sign{sid}"',
            f'target = "sign {sid}"',
            f"z_m = {EYE_Z}",
            "spacing_m = 0.1",
            "min_xy = [0.0, 0.0]",
            "max_xy = [20.0, 10.0]",
        ]
    return "\n".join(lines) + "\n"


def run_fdsvismap(work):
    """fdsvismap's read + compute in `work`; returns (seconds, VisMap)."""
    from fdsvismap import VisMap

    t = time.perf_counter()
    vis = VisMap()
    vis.read_fds_data(str(work), fds_slc_height=2)
    vis.set_time_points(vis.fds_time_points)
    for sid, x, y, alpha in SIGNS:
        vis.add_sign(sid, x, y, 3, alpha)
    vis.compute_all(view_angle=True)
    return time.perf_counter() - t, vis


def main():
    case = bc.shared_or_skip("data/fds_real/fdsvismap_room_fire")
    bc.sightline_or_skip()
    try:
        import fdsvismap  # noqa: F401
        from importlib.metadata import version

        fv = version("fdsvismap")
    except ImportError:
        print("skipped: fdsvismap is not installed (python3 -m venv venv-fdsvismap && "
              "venv-fdsvismap/bin/pip install fdsvismap==0.3.3, then run this script with that venv's python)")
        return

    # fdsreader logs a traceback for every file of the .smv that is not in the copy (csv,
    # smoke3d): not needed here.
    logging.getLogger().setLevel(logging.ERROR)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        work = tmp / "fds"
        work.mkdir()
        for f in case.iterdir():
            if f.suffix in (".smv", ".fds", ".out") or f.name.endswith("_3.sf") or f.name.endswith("_3.sf.bnd"):
                shutil.copy(f, work / f.name)
        t_cold, vis = run_fdsvismap(work)
        n_times = len(vis.vismap_time_points)
        print(f"fdsvismap {fv}: read + compute, {n_times} frames x {len(SIGNS)} signs on a "
              f"{len(vis.all_x_coords)} x {len(vis.all_y_coords)} grid: {t_cold:.3f} s (fresh copy)")
        t_warm, vis = run_fdsvismap(work)
        print(f"fdsvismap {fv}: read + compute again in the same folder (fdsreader cache): {t_warm:.3f} s")

        runs = {}
        for lean in (False, True):
            kind = "numbers only" if lean else "default outputs"
            scene = tmp / f"scene-{int(lean)}.toml"
            od = tmp / f"out-{int(lean)}"
            scene.write_text(scene_text(case / "model.smv", od, lean))
            for label in ("tables built", "tables reused"):
                wall, st = bc.run_sightline(scene)
                runs[(lean, label)] = st.get("total", wall)
                print(f"sightline render ({kind}, {label}): {wall:.3f} s wall; {bc.fmt_stages(st)}")
            if not lean:
                with open(od / "maps.csv") as fh:
                    rows = list(csv.DictReader(fh))
                frames = len({r["frame"] for r in rows})
                print(f"  sightline frames: {frames}; maps.csv columns: {', '.join(rows[0].keys())}")
                for tt in CHECK_TIMES:
                    for sid, *_ in SIGNS:
                        f_share = float(np.asarray(vis.get_sign_vismap(sid, tt), dtype=bool).mean())
                        near = min(rows, key=lambda r: (abs(float(r["time_s"]) - tt), r["map"] != f"sign{sid}"))
                        s_row = [r for r in rows if r["map"] == f"sign{sid}" and r["time_s"] == near["time_s"]][0]
                        print(f"  t = {tt:g} s sign {sid}: visible share fdsvismap {f_share:.4f}, "
                              f"sightline {float(s_row['visible_fraction']):.4f}")

    print("ratios (target >= 5x, fdsvismap read + compute / sightline whole run):")
    for (lean, label), t in runs.items():
        kind = "numbers only" if lean else "default outputs"
        print(f"  fdsvismap fresh {t_cold:.3f} s / sightline ({kind}, {label}) {t:.3f} s = {t_cold / t:.1f}x; "
              f"fdsvismap cached {t_warm:.3f} s: {t_warm / t:.1f}x")


if __name__ == "__main__":
    main()
