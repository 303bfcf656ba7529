"""Errors are Python exceptions (sightline.SightlineError, a ValueError) with the message the
`sightline` command prints after `error: `, and nothing panics into Python."""
from __future__ import annotations

import math

import numpy as np
import pytest

import sightline
from conftest import ROOM_FIRE, paper_camera, room_scene, run_cli, write_scene


def cli_error(cli, scene) -> str:
    done = run_cli(cli, "render", scene, "--quiet")
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith("error: ") and done.stderr.endswith("\n"), done.stderr
    # The command prints `error: ` + the message + a newline, and nothing else.
    return done.stderr[len("error: ") : -1]


def test_bad_path_has_the_cli_message(cli, tmp_path):
    missing = tmp_path / "no_such_case.smv"
    scene = write_scene(tmp_path / "scene.toml", room_scene(tmp_path / "out").replace(str(ROOM_FIRE), str(missing)))
    expected = cli_error(cli, scene)
    with pytest.raises(sightline.SightlineError) as err:
        sightline.open(missing)
    assert str(err.value) == expected
    assert str(missing) in expected and "caused by" in expected


def test_unknown_quantity_has_the_cli_message(cli, tmp_path):
    scene = write_scene(tmp_path / "scene.toml", room_scene(tmp_path / "out", extra_data='quantity = "nope"\n'))
    expected = cli_error(cli, scene)
    with pytest.raises(sightline.SightlineError) as err:
        sightline.open(ROOM_FIRE, quantity="nope")
    # The command names the scene file the setting came from; Python has none.
    assert expected == f"{scene}: {err.value}"
    assert "no source holds 'nope'; available: 'rho*Ysoot'" in str(err.value)
    with pytest.raises(sightline.SightlineError) as err2:
        sightline.open(ROOM_FIRE).view(paper_camera(), quantity="nope")
    assert str(err2.value) == str(err.value)


def test_impossible_camera_has_the_cli_message(cli, tmp_path, room_case):
    camera = "eye = [-5.0, 15.0, 2.0]\nlook_at = [30.0, 15.0, 2.0]\nresolution = [24, 16]\n"
    scene = write_scene(tmp_path / "scene.toml", room_scene(tmp_path / "out", camera=camera))
    expected = cli_error(cli, scene)
    with pytest.raises(sightline.SightlineError) as err:
        room_case.view(sightline.Camera(eye=(-5.0, 15.0, 2.0), look_at=(30.0, 15.0, 2.0), resolution=(24, 16)))
    assert expected == f"{scene}: {err.value}"
    assert str(err.value).startswith("key `camera.eye`: ")


@pytest.mark.parametrize(
    "case",
    ["missing scene", "unknown key", "eye outside", "bad camera"],
)
def test_render_raises_exactly_what_the_command_prints(cli, tmp_path, case):
    out = tmp_path / "out"
    if case == "missing scene":
        scene = tmp_path / "nothing.toml"
    elif case == "unknown key":
        scene = write_scene(tmp_path / "scene.toml", room_scene(out).replace("[frames]\n", "[frames]\nspeed = 3\n"))
    elif case == "eye outside":
        cam = "eye = [0.5, 45.0, 2.0]\nlook_at = [30.0, 15.0, 2.0]\nresolution = [24, 16]\n"
        scene = write_scene(tmp_path / "scene.toml", room_scene(out, camera=cam))
    else:
        cam = "eye = [0.5, 15.0, 2.0]\nlook_at = [0.5, 15.0, 9.0]\nresolution = [24, 16]\n"
        scene = write_scene(tmp_path / "scene.toml", room_scene(out, camera=cam))
    expected = cli_error(cli, scene)
    with pytest.raises(sightline.SightlineError) as err:
        sightline.render(scene)
    assert str(err.value) == expected
    assert not out.exists()  # nothing written on error


def test_camera_settings_name_their_key():
    cases = {
        "camera.up": dict(eye=(1, 1, 1), look_at=(1, 1, 5)),
        "camera.resolution": dict(eye=(1, 1, 1), look_at=(5, 1, 1), resolution=(0, 10)),
        "camera.eye": dict(eye=(math.nan, 1, 1), look_at=(5, 1, 1)),
        "camera.look_at": dict(eye=(1, 1, 1), look_at=(1, 1, 1)),
        "camera viewport": dict(eye=(1, 1, 1), look_at=(5, 1, 1), vertical_fov_deg=200.0),
        "camera": dict(eye=(1, 1, 1)),
    }
    for key, kwargs in cases.items():
        with pytest.raises(sightline.SightlineError, match=f"^key `{key}`: "):
            sightline.Camera(**kwargs)
    with pytest.raises(sightline.SightlineError, match="together"):
        sightline.Camera(eye=(1, 1, 1), look_at=(5, 1, 1), viewport_distance_m=1.0)


def _grid_case():
    g = sightline.Grid([0, 1, 2], [0, 1], [0, 1])
    return g, g.case(extinction=np.ones(g.shape))


# Each raises a SightlineError; a Rust panic would surface as pyo3's PanicException, a
# BaseException that these checks do not accept.
BAD_CALLS = {
    "optics preset": lambda: sightline.Optics(preset="coal"),
    "optics both": lambda: sightline.Optics(1.0, preset="polystyrene"),
    "optics negative": lambda: sightline.Optics(mass_extinction_m2_per_g=-1.0),
    "target size": lambda: sightline.Target("t", (0, 0, 0), 0.0, 1.0, (1, 0, 0)),
    "target direction": lambda: sightline.Target("t", (0, 0, 0), 1.0, 1.0, (0, 0, 1)),
    "grid one node": lambda: sightline.Grid([0.0], [0, 1], [0, 1]),
    "grid not increasing": lambda: sightline.Grid([0, 2, 1], [0, 1], [0, 1]),
    "grid nan": lambda: sightline.Grid([0, math.nan], [0, 1], [0, 1]),
    "grid solid shape": lambda: sightline.Grid([0, 1, 2], [0, 1], [0, 1], solid=np.zeros((3, 1, 1), bool)),
    "field shape": lambda: _grid_case()[0].case(extinction=np.ones((5, 5, 5))),
    "no field": lambda: _grid_case()[0].case(),
    "two fields": lambda: _grid_case()[0].case(extinction=np.ones((2, 1, 1)), soot_density=np.ones((2, 1, 1))),
    "frames without times": lambda: _grid_case()[0].case(extinction=np.ones((3, 2, 1, 1))),
    "times count": lambda: _grid_case()[0].case(extinction=np.ones((3, 2, 1, 1)), times=[0, 1]),
    "times order": lambda: _grid_case()[0].case(extinction=np.ones((2, 2, 1, 1)), times=[1, 0]),
    "eye in a solid": lambda: sightline.Grid([0, 1, 2], [0, 1], [0, 1], solid=np.array([[[True]], [[False]]]))
    .case(extinction=np.ones((2, 1, 1)))
    .view(sightline.Camera(eye=(0.5, 0.5, 0.5), direction=(1, 0, 0))),
    "nan in field": lambda: sightline.Grid([0, 1, 2], [0, 1], [0, 1])
    .case(extinction=np.array([[[1.0]], [[math.nan]]]))
    .view(sightline.Camera(eye=(0.5, 0.5, 0.5), direction=(1, 0, 0)))
    .optical_depth(),
    "t not finite": lambda: _grid_case()[1].view(sightline.Camera(eye=(0.5, 0.5, 0.5), direction=(1, 0, 0))).optical_depth(t=math.nan),
    "frame out of range": lambda: _grid_case()[1].view(sightline.Camera(eye=(0.5, 0.5, 0.5), direction=(1, 0, 0))).optical_depth(frame=5),
    "t and frame": lambda: _grid_case()[1].view(sightline.Camera(eye=(0.5, 0.5, 0.5), direction=(1, 0, 0))).stats(t=0.0, frame=0),
    "no such map": lambda: _grid_case()[1].view(sightline.Camera(eye=(0.5, 0.5, 0.5), direction=(1, 0, 0))).floor_map("x", t=0),
    "method": lambda: _grid_case()[1].view(sightline.Camera(eye=(0.5, 0.5, 0.5), direction=(1, 0, 0)), method="magic"),
    "step with exact": lambda: _grid_case()[1].view(sightline.Camera(eye=(0.5, 0.5, 0.5), direction=(1, 0, 0)), step_m=0.1),
    "threshold": lambda: _grid_case()[1].view(sightline.Camera(eye=(0.5, 0.5, 0.5), direction=(1, 0, 0)), obscured_threshold=2.0),
    "stride": lambda: _grid_case()[1].view(sightline.Camera(eye=(0.5, 0.5, 0.5), direction=(1, 0, 0)), stride=0),
    "map spacing": lambda: _grid_case()[1].view(
        sightline.Camera(eye=(0.5, 0.5, 0.5), direction=(1, 0, 0)),
        targets=[sightline.Target("t", (2.0, 0.5, 0.5), 0.5, 0.5, (0, 1, 0))],
        maps=[sightline.FloorMap("m", "t", 0.5, spacing_m=0.0)],
    ),
    "map of no target": lambda: _grid_case()[1].view(
        sightline.Camera(eye=(0.5, 0.5, 0.5), direction=(1, 0, 0)), maps=[sightline.FloorMap("m", "nothing", 0.5)]
    ),
    "fds source on openfoam": lambda: sightline.open(ROOM_FIRE, source="slice3d"),
    "unknown source": lambda: sightline.open(ROOM_FIRE, source="telepathy"),
    "patch class": lambda: sightline.open(ROOM_FIRE, patches={"inlet": "door"}),
    "missing field": lambda: sightline.open(ROOM_FIRE, density="rhoo"),
    "inspect missing": lambda: sightline.inspect("/no/such/case.smv"),
    "render missing": lambda: sightline.render("/no/such/scene.toml"),
}


@pytest.mark.parametrize("name", sorted(BAD_CALLS))
def test_bad_input_raises_a_sightline_error(name):
    try:
        BAD_CALLS[name]()
    except sightline.SightlineError as e:
        assert str(e).strip(), name
        assert "internal error" not in str(e)
    except BaseException as e:  # noqa: BLE001 - a panic or a wrong type fails the test
        pytest.fail(f"{name}: raised {type(e).__module__}.{type(e).__name__}: {e}")
    else:
        pytest.fail(f"{name}: no error")


def test_wrong_types_are_type_errors():
    with pytest.raises(TypeError):
        sightline.Camera(eye="here", look_at=(1, 2, 3))
    with pytest.raises(TypeError):
        sightline.open(ROOM_FIRE).view("camera")
