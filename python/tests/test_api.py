"""The API's shapes, dtypes and objects on the shipped room fire (the paper's case study)."""
from __future__ import annotations

import numpy as np
import pytest

import sightline
from conftest import ROOM_FIRE, paper_camera


def test_case_describes_what_inspect_says(room_case):
    assert room_case.format == "OpenFOAM"
    assert room_case.cells == 8910
    times = room_case.times
    assert times.dtype == np.float64 and times.shape == (61,)
    np.testing.assert_allclose(times, np.arange(61) * 5.0)
    lo, hi = room_case.bounds
    np.testing.assert_allclose(lo, (0, 0, 0), atol=1e-9)
    np.testing.assert_allclose(hi, (30, 30, 10), atol=1e-9)
    assert room_case.meshes == []  # polyhedral, not rectilinear
    assert room_case.polyhedral["cells"] == 8910
    q = room_case.quantities
    assert [s["label"] for s in q] == ["rho*Ysoot"]
    assert q[0]["location"] == "cell" and len(q[0]["times_s"]) == 61
    classes = {s["class"] for s in room_case.surfaces}
    assert classes <= {"wall", "obstruction", "opening"} and "opening" in classes
    report = sightline.inspect(ROOM_FIRE)
    assert report["cells"] == 8910 and report["sources"][0]["label"] == "rho*Ysoot"
    assert room_case.report()["sources"] == report["sources"]


def test_view_arrays_have_the_image_shape_and_dtype(room_view):
    assert room_view.shape == (160, 240)
    assert room_view.times.dtype == np.float64 and room_view.times.shape == (61,)
    tau = room_view.optical_depth(t=120.0)
    assert tau.dtype == np.float32 and tau.shape == (160, 240)
    op = room_view.opacity(t=120.0)
    assert op.dtype == np.float32 and op.shape == (160, 240)
    np.testing.assert_allclose(op, 1.0 - np.exp(-tau.astype(np.float64)), atol=1e-6)
    assert room_view.hit_distance.dtype == np.float32 and room_view.hit_distance.shape == (160, 240)
    assert room_view.hit_class.dtype == np.uint8 and set(np.unique(room_view.hit_class)) <= {0, 1, 2}
    assert room_view.clear_scene.shape == (160, 240, 3) and room_view.clear_scene.dtype == np.float32
    # The nearest frame is taken; frame numbers work too.
    np.testing.assert_array_equal(room_view.optical_depth(t=121.0), tau)
    np.testing.assert_array_equal(room_view.optical_depth(frame=24), tau)


def test_row_zero_is_the_top_of_the_image(room_view):
    # Smoke fills the hall from the ceiling down: at 120 s the top rows (looking up) see far
    # more of it than the bottom rows (looking at the floor near the door).
    tau = room_view.optical_depth(t=120.0)
    assert tau[:20].mean() > 10 * tau[-20:].mean()
    # and the top rows' lines of sight end at the ceiling, closer than the far wall's
    assert room_view.hit_distance[0].max() < room_view.hit_distance[80].max()


def test_stats_and_series_agree_and_match_the_api_example(room_view):
    s = room_view.stats(t=120.0)
    assert set(s) == {"frame", "time_s", "mean_opacity", "std_opacity", "obscured_fraction"}
    # The numbers `cargo run --example api` prints for the same camera and optics.
    assert s["time_s"] == 120.0 and s["frame"] == 24
    assert round(s["mean_opacity"], 6) == 0.346493
    assert round(s["std_opacity"], 6) == 0.423063
    series = room_view.series()
    for key in ("time_s", "mean_opacity", "std_opacity", "obscured_fraction", "mean_visibility_m"):
        assert series[key].dtype == np.float64 and series[key].shape == (61,)
    np.testing.assert_array_equal(series["time_s"], room_view.times)
    assert series["mean_opacity"][24] == s["mean_opacity"]
    assert series["std_opacity"][24] == s["std_opacity"]
    a = series["summary"]["lambda_max_A"]
    assert a["lambda"] == pytest.approx(series["std_opacity"].max())


def test_frame_holds_everything(room_case):
    door = sightline.Target("window centre", (30.0, 15.0, 6.0), 2.0, 2.0, (0, 1, 0))
    sign = sightline.Target("exit sign", (15.0, 0.0, 2.5), 1.2, 0.4, (1, 0, 0), sign=True)
    fmap = sightline.FloorMap("exit", "exit sign", z_m=1.8, spacing_m=1.0)
    view = room_case.view(
        paper_camera((120, 80)), sightline.Optics(preset="polystyrene"), targets=[door, sign], maps=[fmap]
    )
    assert view.target_names == ["window centre", "exit sign"] and view.map_names == ["exit"]
    f = view.frame(t=240.0)
    assert f["optical_depth"].shape == (80, 120)
    assert f["visibility_distance_m"].dtype == np.float32 and f["visibility_distance_m"].shape == (80, 120)
    w = f["targets"]["window centre"]
    assert w["pixels"] > 0 and w["transmission"] == pytest.approx(np.exp(-w["mean_optical_depth"]))
    assert w["visible"] == (w["mean_optical_depth"] <= 3.0)
    m = f["maps"]["exit"]
    assert m["optical_depth"].shape == (len(m["y"]), len(m["x"])) == (30, 30)
    np.testing.assert_allclose(m["x"], np.arange(30) + 0.5)
    np.testing.assert_allclose(m["y"], 29.5 - np.arange(30))  # row 0 at the largest y
    assert view.floor_map("exit", t=240.0)["visible_fraction"] == m["visible_fraction"]
    series = view.series()
    assert series["targets"]["window centre"]["mean_optical_depth"].shape == (61,)
    assert series["maps"]["exit"]["visible_fraction"][48] == m["visible_fraction"]


def test_floor_map_of_a_case_has_coordinates_and_matches_the_view(room_case):
    sign = sightline.Target("exit sign", (15.0, 0.0, 2.5), 1.2, 0.4, (1, 0, 0), sign=True)
    optics = sightline.Optics(preset="polystyrene")
    fm = room_case.floor_map(sign, z_m=1.8, spacing_m=1.0, optics=optics)
    assert fm.shape == (30, 30)
    assert fm.x.dtype == np.float64 and fm.x.shape == (30,) and fm.y.shape == (30,)
    tau = fm.optical_depth(t=300.0)
    assert tau.dtype == np.float32 and tau.shape == (30, 30)
    # The same map through a camera view gives the same τ: the map does not depend on it.
    view = room_case.view(
        paper_camera((8, 8)), optics, targets=[sign], maps=[sightline.FloorMap("m", "exit sign", 1.8, 1.0)]
    )
    np.testing.assert_array_equal(view.floor_map(t=300.0)["optical_depth"], tau)
    series = fm.series()
    assert series["visible_fraction"].shape == (61,)
    assert series["visible_fraction"][0] > series["visible_fraction"][-1]  # smoke hides the sign


def test_set_camera_rebuilds_only_the_view(room_case):
    view = room_case.view(paper_camera((60, 40)), sightline.Optics(preset="polystyrene"))
    before = view.optical_depth(t=240.0)
    view.set_camera(paper_camera((30, 20)))
    assert view.shape == (20, 30)
    view.set_camera(paper_camera((60, 40)))
    np.testing.assert_array_equal(view.optical_depth(t=240.0), before)


def test_frame_range_and_optics_scale_tau(room_case):
    cam = paper_camera((48, 32))
    v10 = room_case.view(cam, sightline.Optics(mass_extinction_m2_per_g=10.0), start_s=100, end_s=200, stride=2)
    np.testing.assert_array_equal(v10.times, np.arange(100, 201, 10, dtype=float))
    v5 = room_case.view(cam, sightline.Optics(mass_extinction_m2_per_g=5.0), start_s=100, end_s=200, stride=2)
    # τ is linear in α_m (Eq. 7), to the table's f32 weights.
    np.testing.assert_allclose(v5.optical_depth(t=180.0) * 2, v10.optical_depth(t=180.0), rtol=1e-5, atol=1e-6)


def test_settings_repr_and_properties():
    cam = paper_camera()
    assert cam.resolution == (240, 160) and cam.shape == (160, 240)
    np.testing.assert_allclose(cam.forward, (1, 0, 0))
    assert "Camera(eye=(0.5, 15.0, 2.0)" in repr(cam)
    opt = sightline.Optics(preset="polystyrene")
    assert opt.mass_extinction_m2_per_g == 10.0 and opt.soot_yield == 0.164
    assert opt.mass_optical_density_m2_per_g == pytest.approx(0.79)
    assert sightline.Optics().mass_extinction_m2_per_g == 8.7
    t = sightline.Target("door", (0, 1, 1), 1, 2, (0, 1, 0))
    assert t.visibility_factor == 3.0 and not t.sign and t.centre == (0, 1, 1)
    assert sightline.Target("s", (0, 1, 1), 1, 2, (0, 1, 0), sign=True).visibility_factor == 8.0
    assert isinstance(sightline.SightlineError("x"), ValueError)
    assert sightline.__version__


def test_times_and_interpolation(room_case):
    cam, optics = paper_camera((48, 32)), sightline.Optics(preset="polystyrene")
    nearest = room_case.view(cam, optics, times_s=[119.0, 241.0])
    np.testing.assert_array_equal(nearest.times, [120.0, 240.0])
    between = room_case.view(cam, optics, times_s=[122.5], interpolate=True)
    np.testing.assert_array_equal(between.times, [122.5])
    frames = room_case.view(cam, optics, times_s=[120.0, 125.0])
    # α is blended linearly in time, and τ = A·α is linear in α.
    expected = 0.5 * (frames.optical_depth(frame=0).astype(np.float64) + frames.optical_depth(frame=1))
    np.testing.assert_allclose(between.optical_depth(), expected, rtol=1e-5, atol=1e-6)
    assert not np.allclose(frames.optical_depth(frame=0), frames.optical_depth(frame=1))
    with pytest.raises(sightline.SightlineError, match="^key `frames`: give times_s or a range"):
        room_case.view(cam, optics, times_s=[1.0], start_s=0.0)
    with pytest.raises(sightline.SightlineError, match="^key `frames.times_s`: 400 s is outside"):
        room_case.view(cam, optics, times_s=[400.0], interpolate=True)
