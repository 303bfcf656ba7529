"""The Python results equal the `sightline` command's for the same scene: optical depth per
pixel, frames.csv's statistics, and `sightline.render` writing what the command writes."""
from __future__ import annotations

import csv
import json
import pathlib

import numpy as np
import pytest

import sightline
from conftest import paper_camera, room_scene, run_cli, write_scene


def cli_optical_depth(out: pathlib.Path, k: int) -> np.ndarray:
    """Frame k's τ as the command wrote it: optical_depth_NNNN.npy, or the stack
    optical_depth.npy (T×H×W)."""
    per_frame = out / f"optical_depth_{k:04d}.npy"
    if per_frame.exists():
        return np.load(per_frame)
    return np.load(out / "optical_depth.npy")[k]


def frames_csv(out: pathlib.Path) -> list[dict[str, float]]:
    with open(out / "frames.csv", newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


@pytest.fixture(scope="module")
def cli_run(cli, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cli")
    out = tmp / "out"
    scene = write_scene(tmp / "scene.toml", room_scene(out))
    done = run_cli(cli, "render", scene, "--quiet")
    assert done.returncode == 0, done.stderr
    return scene, out


def test_optical_depth_equals_the_cli_arrays(cli_run, room_view):
    _, out = cli_run
    for k, t in enumerate((120.0, 240.0)):
        cli_tau = cli_optical_depth(out, k)
        py_tau = room_view.optical_depth(t=t)
        assert cli_tau.dtype == py_tau.dtype == np.float32
        assert cli_tau.shape == py_tau.shape == (160, 240)
        diff = float(np.max(np.abs(py_tau.astype(np.float64) - cli_tau)))
        print(f"t = {t} s: max |tau_py - tau_cli| = {diff:.3g}, max tau = {cli_tau.max():.4f}")
        assert diff <= 1e-6
        assert cli_tau.max() > 1.0  # a real comparison: thick smoke in both frames


def test_stats_equal_frames_csv(cli_run, room_view):
    _, out = cli_run
    rows = frames_csv(out)
    assert [r["time_s"] for r in rows] == [120.0, 240.0]
    for row in rows:
        s = room_view.stats(t=row["time_s"])
        for key in ("mean_opacity", "std_opacity", "obscured_fraction"):
            assert s[key] == pytest.approx(row[key], abs=1e-6), key


def test_render_writes_what_the_command_writes(cli_run, tmp_path):
    _, cli_out = cli_run
    out = tmp_path / "out"
    scene = write_scene(tmp_path / "scene.toml", room_scene(out))
    summary = sightline.render(scene)
    assert summary["frames"] == 2
    assert pathlib.Path(summary["out_dir"]).resolve() == out.resolve()
    assert summary["table_entries"] > 0 and "rho*Ysoot" in summary["source"]
    report = summary["report"]
    assert report == json.loads((out / "summary.json").read_text())
    assert report["frames"] == 2 and report["first_time_s"] == 120.0
    for k in (0, 1):
        np.testing.assert_array_equal(cli_optical_depth(out, k), cli_optical_depth(cli_out, k))
    assert frames_csv(out) == frames_csv(cli_out)
    # A second run reuses the saved ray table, as the command does.
    again = sightline.render(scene, threads=1)
    assert again["table_reused"] is True
    np.testing.assert_array_equal(cli_optical_depth(out, 1), cli_optical_depth(cli_out, 1))


FDS_CASE = pathlib.Path(__file__).resolve().parents[2] / "testdata" / "fds" / "room_fire_2mesh" / "model.smv"


def test_fds_two_meshes_equal_the_cli(cli, tmp_path):
    # A real FDS 6.7.9 run cut to two meshes: SMOKE3D soot on nodes, a ray crossing the mesh
    # boundary at x = 5 m; every frame compared.
    out = tmp_path / "out"
    scene = write_scene(
        tmp_path / "scene.toml",
        f'[data]\npath = "{FDS_CASE}"\n[optics]\npreset = "fds-default"\n'
        "[camera]\neye = [0.5, 2.5, 1.5]\nlook_at = [9.5, 2.5, 2.0]\nvertical_fov_deg = 60.0\nresolution = [96, 64]\n"
        f'[output]\ndir = "{out}"\nimages = false\nanimation = "none"\n',
    )
    done = run_cli(cli, "render", scene, "--quiet")
    assert done.returncode == 0, done.stderr
    case = sightline.open(FDS_CASE)
    assert case.format.startswith("FDS") and len(case.meshes) == 2
    cam = sightline.Camera(eye=(0.5, 2.5, 1.5), look_at=(9.5, 2.5, 2.0), vertical_fov_deg=60.0, resolution=(96, 64))
    view = case.view(cam, sightline.Optics(preset="fds-default"))
    assert view.source["location"] == "node"
    np.testing.assert_array_equal(view.times, case.times)
    rows = frames_csv(out)
    assert len(rows) == len(view.times) == 3
    for k, row in enumerate(rows):
        cli_tau = cli_optical_depth(out, k)
        diff = float(np.max(np.abs(view.optical_depth(frame=k).astype(np.float64) - cli_tau)))
        print(f"FDS frame {k} (t = {row['time_s']:g} s): max |tau_py - tau_cli| = {diff:.3g}, max tau = {cli_tau.max():.4f}")
        assert diff <= 1e-6
        assert view.stats(frame=k)["std_opacity"] == pytest.approx(row["std_opacity"], abs=1e-6)
    assert cli_optical_depth(out, 2).max() > 0.1
