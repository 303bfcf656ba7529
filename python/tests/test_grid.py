"""`sightline.Grid`: numpy fields ray-cast with no file, against answers computed here from the
camera model alone (README/ARCHITECTURE: one ray per pixel centre through a viewport plane;
Bouguer's law, τ = ∫α ds = α·L in uniform smoke)."""
from __future__ import annotations

import numpy as np
import pytest

import sightline

# A stretched grid: 12 × 5 × 4 cells over a 10 × 4 × 3 m box, with nodes at x = 6 and z = 1.5.
X = np.array([0.0, 0.5, 1.5, 2.0, 3.0, 4.5, 6.0, 6.5, 7.0, 8.0, 9.0, 9.6, 10.0])
Y = np.array([0.0, 1.0, 1.5, 2.5, 3.2, 4.0])
Z = np.array([0.0, 0.75, 1.5, 2.25, 3.0])
EYE = np.array([1.0, 2.0, 1.5])
W, H = 32, 24
VIEW = dict(viewport_distance_m=1.0, viewport_width_m=1.6, viewport_height_m=1.2)


def camera(resolution=(W, H)):
    return sightline.Camera(eye=tuple(EYE), direction=(1.0, 0.0, 0.0), up=(0, 0, 1), resolution=resolution, **VIEW)


def pixel_directions(w=W, h=H):
    """Unit ray directions (h, w, 3) of the camera above, row 0 at the top."""
    forward, up = np.array([1.0, 0, 0]), np.array([0, 0, 1.0])
    right = np.cross(forward, up)
    hw, hh = 0.5 * VIEW["viewport_width_m"], 0.5 * VIEW["viewport_height_m"]
    u = ((np.arange(w) + 0.5) / w * 2 - 1) * hw
    v = (1 - (np.arange(h) + 0.5) / h * 2) * hh
    d = forward + u[None, :, None] * right + v[:, None, None] * up
    return d / np.linalg.norm(d, axis=2, keepdims=True)


def box_exit(d, lo, hi, origin=EYE):
    """Distance from `origin` along each direction to the box's boundary (m)."""
    with np.errstate(divide="ignore"):
        t = np.where(d > 0, (hi - origin) / d, np.where(d < 0, (lo - origin) / d, np.inf))
    return t.min(axis=-1)


def test_uniform_box_is_alpha_times_length():
    grid = sightline.Grid(X, Y, Z)
    assert grid.shape == (12, 5, 4)
    alpha = 0.25
    view = grid.case(extinction=np.full(grid.shape, alpha)).view(camera())
    tau = view.optical_depth()
    assert tau.dtype == np.float32 and tau.shape == (H, W)
    length = box_exit(pixel_directions(), np.array([0, 0, 0.0]), np.array([10, 4, 3.0]))
    np.testing.assert_allclose(tau, alpha * length, rtol=2e-6)
    np.testing.assert_allclose(view.hit_distance, length, rtol=1e-6)
    assert (view.hit_class == 0).all()  # every line of sight ends at the outer wall
    np.testing.assert_allclose(view.opacity(), 1 - np.exp(-alpha * length), rtol=1e-5)


def test_node_data_and_other_quantities_give_the_same_box():
    grid = sightline.Grid(X.tolist(), Y.tolist(), Z.tolist())  # lists are fine too
    length = box_exit(pixel_directions(), np.array([0, 0, 0.0]), np.array([10, 4, 3.0]))
    nodes = (len(X), len(Y), len(Z))
    # Node data: the exact integral of the trilinear interpolant of a constant is the constant.
    tau = grid.case(extinction=np.full(nodes, 0.4)).view(camera()).optical_depth()
    np.testing.assert_allclose(tau, 0.4 * length, rtol=2e-6)
    # Soot density with α_m = 8.7 m²/g (Eq. 3): FDS's beam-detector case, 71.9 mg/m³ → 0.6255 1/m.
    optics = sightline.Optics(mass_extinction_m2_per_g=8.7)
    v = grid.case(soot_density=np.full(grid.shape, 71.9e-6)).view(camera(), optics)
    np.testing.assert_allclose(v.optical_depth(), 8700 * 71.9e-6 * length, rtol=1e-5)
    assert v.source["quantity"] == "soot density"
    # Density × soot mass fraction (Eq. 7).
    v = grid.case(density=np.full(grid.shape, 1.2), soot_mass_fraction=np.full(grid.shape, 1e-4)).view(
        camera(), sightline.Optics(mass_extinction_m2_per_g=10.0)
    )
    np.testing.assert_allclose(v.optical_depth(), 10_000 * 1.2e-4 * length, rtol=1e-5)


def test_solid_cells_stop_rays():
    grid = sightline.Grid(X, Y, Z)
    solid = np.zeros(grid.shape, dtype=bool)
    solid[np.searchsorted(X, 6.0):, :, :] = True  # every cell beyond x = 6 m
    view = sightline.Grid(X, Y, Z, solid=solid).case(extinction=np.full(grid.shape, 0.5)).view(camera())
    d = pixel_directions()
    walls = box_exit(d, np.array([0, 0, 0.0]), np.array([10, 4, 3.0]))
    to_solid = (6.0 - EYE[0]) / d[..., 0]
    length = np.minimum(walls, to_solid)
    np.testing.assert_allclose(view.optical_depth(), 0.5 * length, rtol=2e-6)
    np.testing.assert_array_equal(view.hit_class, np.where(to_solid < walls, 1, 0))
    assert (view.hit_class == 1).any() and (view.hit_class == 0).any()


def test_row_zero_is_the_top():
    # Smoke only above z = 1.5 m, the eye's height: rays of the upper half of the image travel
    # in it the whole way, those of the lower half never.
    grid = sightline.Grid(X, Y, Z)
    alpha = np.zeros(grid.shape)
    alpha[:, :, 2:] = 1.0
    tau = grid.case(extinction=alpha).view(camera()).optical_depth()
    length = box_exit(pixel_directions(), np.array([0, 0, 0.0]), np.array([10, 4, 3.0]))
    np.testing.assert_allclose(tau[: H // 2], length[: H // 2], rtol=2e-6)
    np.testing.assert_array_equal(tau[H // 2 :], 0.0)


def test_a_time_series_and_its_statistics():
    grid = sightline.Grid(X, Y, Z)
    times = np.array([0.0, 10.0, 20.0, 40.0])
    levels = np.array([0.0, 0.05, 0.2, 0.6])
    field = levels[:, None, None, None] * np.ones((4, *grid.shape))
    case = grid.case(extinction=field, times=times)
    np.testing.assert_array_equal(case.times, times)
    view = case.view(camera(), obscured_threshold=0.5)
    np.testing.assert_array_equal(view.times, times)
    series = view.series()
    length = box_exit(pixel_directions(), np.array([0, 0, 0.0]), np.array([10, 4, 3.0]))
    for k, a in enumerate(levels):
        opacity = 1 - np.exp(-a * length).ravel()
        assert series["mean_opacity"][k] == pytest.approx(opacity.mean(), abs=1e-6)
        assert series["std_opacity"][k] == pytest.approx(opacity.std(ddof=1), abs=1e-6)
        assert series["obscured_fraction"][k] == pytest.approx((opacity >= 0.5).mean(), abs=1e-12)
        np.testing.assert_allclose(view.optical_depth(t=times[k] + 1.0), a * length, rtol=2e-6)
    assert series["summary"]["data"]["format"] == "in-memory grid"


def test_grid_properties():
    grid = sightline.Grid(X, Y, Z)
    np.testing.assert_array_equal(grid.x_edges, X)
    np.testing.assert_array_equal(grid.z_edges, Z)
    assert grid.bounds == ((0.0, 0.0, 0.0), (10.0, 4.0, 3.0))
    case = grid.case(extinction=np.zeros(grid.shape, dtype=np.float32))
    assert case.format == "in-memory grid" and case.cells == 240
    assert case.meshes[0]["cells"] == [12, 5, 4] and case.meshes[0]["stretched"] is True
    assert (case.view(camera((4, 3))).optical_depth() == 0).all()
