"""The GIL is released while sightline computes: a Python thread keeps running during a table
build, a series of frames, and a render."""
from __future__ import annotations

import threading
import time

import sightline
from conftest import paper_camera, room_scene, write_scene

PERIOD_S = 0.001


def ticks_during(call) -> tuple[int, float]:
    """How often a Python thread ticked while `call` ran, and how long it ran (s)."""
    stamps: list[float] = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            stamps.append(time.perf_counter())
            time.sleep(PERIOD_S)

    ticker = threading.Thread(target=tick)
    ticker.start()
    time.sleep(0.05)
    start = time.perf_counter()
    call()
    end = time.perf_counter()
    stop.set()
    ticker.join()
    # Margins: a tick that began just before the call or ended just after does not count.
    inside = sum(1 for s in stamps if start + 0.005 < s < end - 0.005)
    return inside, end - start


def check(call, what):
    inside, took = ticks_during(call)
    expected = took / PERIOD_S
    print(f"{what}: {took:.3f} s, {inside} ticks of a Python thread meanwhile (~{expected:.0f} if never blocked)")
    # Holding the GIL, the ticker could not run at all (at most a tick or two at the edges).
    assert took > 0.05, f"{what} was too quick ({took:.3f} s) to tell"
    assert inside >= 0.2 * expected and inside >= 10, f"{what}: only {inside} ticks in {took:.3f} s"


def test_gil_is_released_while_building_the_table(room_case):
    optics = sightline.Optics(preset="polystyrene")
    check(lambda: room_case.view(paper_camera((1200, 800)), optics), "view (1200 x 800 table)")


def test_gil_is_released_during_a_series(room_case):
    view = room_case.view(paper_camera((480, 320)), sightline.Optics(preset="polystyrene"))
    check(view.series, "series (61 frames, 480 x 320)")


def test_gil_is_released_during_a_render(tmp_path):
    camera = (
        "eye = [0.5, 15.0, 2.0]\nlook_at = [30.0, 15.0, 2.0]\nviewport_distance_m = 1.0\n"
        "viewport_width_m = 2.4\nviewport_height_m = 1.6\nresolution = [480, 320]\n"
    )
    scene = write_scene(tmp_path / "scene.toml", room_scene(tmp_path / "out", camera=camera, times="[60.0, 120.0, 180.0, 240.0]"))
    check(lambda: sightline.render(scene), "render (4 frames, 480 x 320)")


def test_the_check_sees_a_call_that_holds_the_gil():
    # The negative control: CPython's regex engine keeps the GIL for a whole match, and this
    # one backtracks for a while (2^22 ways): the ticker must not run meanwhile.
    import re

    inside, took = ticks_during(lambda: re.match(r"(a+)+b", "a" * 22))
    assert took > 0.05
    assert inside <= 2, f"{inside} ticks while the GIL was held"
