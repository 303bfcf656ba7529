#!/usr/bin/env python3
"""fdsvismap 0.3.3 against sightline on fdsvismap's own room-fire example (issue 11).

Both read the same 2-D SOOT EXTINCTION COEFFICIENT plane (SLCC PBZ = 2.0 m, layer 2.0-2.1 m) of
../shared/data/fds_real/fdsvismap_room_fire and answer, for each 0.1 m floor cell and each of the
example's three signs at 60, 120 and 180 s, "is the sign visible from here?", with the view-angle
rule on (visible iff cos(theta) * min(C / K_mean, 30 m) >= distance; C = 3) and the example's
"visual obstruction" (x 8-8.8, y 4.6-4.8 m) as a solid.

fdsvismap is not a dependency: install it into a scratch venv first,
    python3 -m venv /work/venv-fdsvismap && /work/venv-fdsvismap/bin/pip install fdsvismap==0.3.3
then
    cargo run --release --example fdsvismap_sightline -- <case>/model.smv <out>
    /work/venv-fdsvismap/bin/python tools/fdsvismap_compare.py <case> <out>
It writes fdsvismap_sign<k>_t<t>.npy (bool, rows from the smallest y) beside sightline's arrays
and prints the agreement per sign and time over the floor cells where both have an observer
(cells that neither marks as a solid), with the disagreeing cells split by kind.
"""
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

# The example's three signs, and sign 1 moved 1 cm north (4): fdsvismap snaps sign 1, which sits
# on the cell boundary y = 4.8 m, to the cell below, inside the visual obstruction it is mounted
# on, so from nowhere is it visible; at 4.81 m it snaps to the gas cell above.
SIGNS = [(1, 8.4, 4.8, 0), (2, 9.8, 4.0, 270), (3, 17.0, 10.0, 180), (4, 8.4, 4.81, 0)]
TIMES = [60, 120, 180]


def run_fdsvismap(case: Path, out: Path):
    from fdsvismap import VisMap

    # fdsreader may write its cache next to the data: read a copy of what it needs.
    work = Path(tempfile.mkdtemp(prefix="fdsvismap-"))
    for f in case.iterdir():
        if f.suffix in (".smv", ".fds", ".out") or f.name.endswith("_3.sf") or f.name.endswith("_3.sf.bnd"):
            shutil.copy(f, work / f.name)
    vis = VisMap()
    vis.read_fds_data(str(work), fds_slc_height=2)
    for sid, x, y, alpha in SIGNS:
        vis.add_sign(sid, x, y, 3, alpha)
    vis.set_time_points(TIMES)
    vis.add_visual_obstruction(8, 8.8, 4.6, 4.8)
    vis.compute_all(view_angle=True)
    obst = np.asarray(vis.obstructions_array, dtype=bool)
    np.save(out / "fdsvismap_obstructions.npy", obst)
    maps = {}
    for sid, *_ in SIGNS:
        for t in TIMES:
            m = np.asarray(vis.get_sign_vismap(sid, t), dtype=bool)
            np.save(out / f"fdsvismap_sign{sid}_t{t}.npy", m)
            maps[(sid, t)] = m
    shutil.rmtree(work, ignore_errors=True)
    return maps, obst, (vis.all_x_coords, vis.all_y_coords)


def main():
    case, out = Path(sys.argv[1]), Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    maps, obst, (xs, ys) = run_fdsvismap(case, out)
    print(f"fdsvismap grid: {len(xs)} x {len(ys)} cells, {int(obst.sum())} obstructed")
    worst = 1.0
    for sid, sx, sy, _ in SIGNS:
        for t in TIMES:
            f = maps[(sid, t)]
            s = np.load(out / f"sightline_sign{sid}_t{t}.npy")
            assert f.shape == s.shape, (f.shape, s.shape)
            floor = (s != 2) & ~obst
            sv = s == 1
            agree = (f == sv) & floor
            n = int(floor.sum())
            share = agree.sum() / n
            worst = min(worst, share)
            only_f = floor & f & ~sv
            only_s = floor & sv & ~f
            # Where the disagreeing cells lie: next to a solid (within 2 cells), near the
            # edge of the visible region (a neighbour of the other answer in either map), far.
            from scipy.ndimage import binary_dilation

            near_solid = binary_dilation(obst | (s == 2), iterations=2)
            edge_f = binary_dilation(f, iterations=2) & binary_dilation(~f, iterations=2)
            dis = only_f | only_s
            print(
                f"sign {sid} t = {t:3d} s: {share * 100:6.2f} % of {n} floor cells agree; "
                f"fdsvismap only {int(only_f.sum())}, sightline only {int(only_s.sum())}; "
                f"of the {int(dis.sum())} disagreeing: {int((dis & near_solid).sum())} within 2 cells of a solid, "
                f"{int((dis & edge_f & ~near_solid).sum())} on the edge of fdsvismap's visible region, "
                f"{int((dis & ~edge_f & ~near_solid).sum())} elsewhere"
            )
    print(f"worst agreement: {worst * 100:.2f} %")


if __name__ == "__main__":
    main()
