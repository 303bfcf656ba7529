"""Shared fixtures: the repository, the shipped room fire, the paper's camera, and the
`sightline` command (the CLI) the Python results are checked against.

The CLI is found at $SIGHTLINE_CLI, else <target>/release/sightline ($CARGO_TARGET_DIR or the
repository's target/; `cargo test --release --workspace` builds it). Without it the tests that
compare against it skip with a reason, and fail instead when CI=true.
"""
from __future__ import annotations

import os
import pathlib
import subprocess

import pytest

import sightline

REPO = pathlib.Path(__file__).resolve().parents[2]
ROOM_FIRE = REPO / "examples" / "room_fire" / "data"


def paper_camera(resolution=(240, 160)) -> sightline.Camera:
    """The paper's observer (Fig. 3): the centre door, 2 m high, looking into the room."""
    return sightline.Camera(
        eye=(0.5, 15.0, 2.0),
        look_at=(30.0, 15.0, 2.0),
        up=(0.0, 0.0, 1.0),
        viewport_distance_m=1.0,
        viewport_width_m=2.4,
        viewport_height_m=1.6,
        resolution=resolution,
    )


def cli_path() -> pathlib.Path | None:
    env = os.environ.get("SIGHTLINE_CLI")
    if env:
        return pathlib.Path(env)
    for target in (os.environ.get("CARGO_TARGET_DIR"), REPO / "target"):
        if target:
            p = pathlib.Path(target) / "release" / "sightline"
            if p.is_file():
                return p
    return None


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    p = cli_path()
    if p is None or not p.is_file():
        reason = "no sightline binary (build it with `cargo build --release` or set SIGHTLINE_CLI)"
        if os.environ.get("CI") == "true":
            pytest.fail(reason)
        pytest.skip(f"skipped: {reason}")
    return p


def run_cli(cli: pathlib.Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="session")
def room_case() -> sightline.Case:
    return sightline.open(ROOM_FIRE)


@pytest.fixture(scope="session")
def room_view(room_case) -> sightline.View:
    return room_case.view(paper_camera(), optics=sightline.Optics(preset="polystyrene"))


def write_scene(path: pathlib.Path, body: str) -> pathlib.Path:
    path.write_text(body)
    return path


def room_scene(out: pathlib.Path, extra_data: str = "", camera: str | None = None, times: str = "[120.0, 240.0]") -> str:
    """The paper's scene on the shipped room fire, as a scene file's text (absolute paths)."""
    camera = camera or (
        "eye = [0.5, 15.0, 2.0]\nlook_at = [30.0, 15.0, 2.0]\nup = [0.0, 0.0, 1.0]\n"
        "viewport_distance_m = 1.0\nviewport_width_m = 2.4\nviewport_height_m = 1.6\nresolution = [240, 160]\n"
    )
    return (
        f'[data]\npath = "{ROOM_FIRE}"\n{extra_data}'
        '[optics]\npreset = "polystyrene"\n'
        f"[camera]\n{camera}"
        f"[frames]\ntimes_s = {times}\n"
        f'[output]\ndir = "{out}"\nimages = false\nanimation = "none"\n'
    )
