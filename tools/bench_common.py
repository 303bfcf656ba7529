"""Shared pieces of the speed comparisons in tools/bench_*.py (docs/benchmarks.md).

Nothing here is timed. It finds the repository and the shared data beside it (``../shared``
relative to the repository root), reads the 0.5 m OpenFOAM room fire's cell fields with NumPy
(binary or ASCII ``volScalarField``, gzip), gives the paper camera's pixel rays, writes scene
files for the sightline command and runs it with ``--timings``.
"""
import gzip
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
SIGHTLINE = TARGET / "release" / "sightline"

# The paper camera of examples/room_fire/scene.toml.
EYE = np.array([0.5, 15.0, 2.0])
LOOK_AT = np.array([30.0, 15.0, 2.0])
UP = np.array([0.0, 0.0, 1.0])
VIEWPORT_DISTANCE_M, VIEWPORT_WIDTH_M, VIEWPORT_HEIGHT_M = 1.0, 2.4, 1.6
WIDTH, HEIGHT = 240, 160
ALPHA_M_M2_PER_KG = 10_000.0  # polystyrene, 10 m2/g


def shared_or_skip(rel):
    """The shared data path `rel`, or print a skip reason and exit 0 when it is absent."""
    p = SHARED / rel
    if not p.exists():
        print(f"skipped: {p} is absent (the shared data folder beside the repository)")
        sys.exit(0)
    return p


def sightline_or_skip():
    if not SIGHTLINE.exists():
        print(f"skipped: {SIGHTLINE} is absent; build it with `cargo build --release` "
              "(CARGO_TARGET_DIR as for the build)")
        sys.exit(0)
    return SIGHTLINE


def foam_times(case):
    """The time folders of an OpenFOAM case, sorted by time: [(time_s, folder)]."""
    out = []
    for d in case.iterdir():
        if d.is_dir():
            try:
                out.append((float(d.name), d))
            except ValueError:
                pass
    return sorted(out)


def read_foam_scalar(path, n_cells):
    """internalField of a volScalarField (gzip or plain, binary or ASCII) as float64[n_cells]."""
    raw = gzip.open(path).read() if path.suffix == ".gz" else path.read_bytes()
    head = raw[:4096].decode("latin-1")
    m = re.search(r"internalField\s+uniform\s+([^;]+);", head)
    if m:
        return np.full(n_cells, float(m.group(1)))
    m = re.search(r"internalField\s+nonuniform\s+List<scalar>\s*(\d+)\s*\(", raw.decode("latin-1"))
    if not m or int(m.group(1)) != n_cells:
        raise ValueError(f"{path}: no nonuniform internalField of {n_cells} scalars")
    start = m.end()
    if re.search(r"format\s+binary", head):
        return np.frombuffer(raw, dtype="<f8", count=n_cells, offset=start).copy()
    body = raw[start:raw.index(b")", start)].split()
    return np.array(body, dtype=np.float64)


def pixel_directions():
    """Unit directions of the rays through the pixel centres, (HEIGHT*WIDTH, 3), row 0 at the top,
    column 0 at the viewer's left (right = forward x up)."""
    f = LOOK_AT - EYE
    f /= np.linalg.norm(f)
    r = np.cross(f, UP)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    cols = (np.arange(WIDTH) + 0.5) / WIDTH - 0.5
    rows = 0.5 - (np.arange(HEIGHT) + 0.5) / HEIGHT
    uu, vv = np.meshgrid(cols * VIEWPORT_WIDTH_M, rows * VIEWPORT_HEIGHT_M)
    d = VIEWPORT_DISTANCE_M * f + uu[..., None] * r + vv[..., None] * u
    d = d.reshape(-1, 3)
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def room_fire_scene(data, out_dir, method="exact", lean=False):
    """examples/room_fire/scene.toml pointed at `data`, writing to `out_dir`, without the gallery;
    `lean`: numbers only (no per-frame images, arrays or figures)."""
    text = (ROOT / "examples/room_fire/scene.toml").read_text()
    text = text.replace('path = "data"', f'path = "{data}"')
    text = text.replace('dir = "../../out/room_fire"', f'dir = "{out_dir}"')
    text = text.replace('gallery_dir = "../../docs/gallery"', "")
    text = text.replace('method = "exact"', f'method = "{method}"')
    if lean:
        text = text.replace("obscured_threshold = 0.5",
                            'obscured_threshold = 0.5\narrays = false\nimages = false\nanimation = "none"')
        text = text.replace("grid_times_s", "# grid_times_s").replace("contour_times_s", "# contour_times_s")
    return text


def run_sightline(scene_path, threads=None):
    """Runs `sightline render SCENE --timings --quiet`; returns (wall s, {stage: s})."""
    cmd = [str(sightline_or_skip()), "render", str(scene_path), "--timings", "--quiet", "--force"]
    if threads:
        cmd += ["--threads", str(threads)]
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    stages = {}
    for line in (p.stderr + p.stdout).splitlines():
        m = re.match(r"^([a-z ]+): ([0-9.]+) s$", line.strip())
        if m:
            stages[m.group(1)] = float(m.group(2))
    return wall, stages


def sightline_bench():
    """Runs `cargo bench --bench room_fire` (same CARGO_TARGET_DIR) and returns its output and
    the figures parsed from it: compute only over all frames (s; the products of several frames
    per pass over the table, as a run computes them, where the bench prints that line), frames,
    ray-table build (s)."""
    p = subprocess.run(["cargo", "bench", "--bench", "room_fire"], cwd=ROOT, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"cargo bench --bench room_fire failed:\n{p.stderr[-3000:]}")
    out = p.stdout
    m = re.search(r"compute only: ([0-9.]+) s for (\d+) frames", out)
    compute, frames = (float(m.group(1)), int(m.group(2))) if m else (float("nan"), 0)
    m = re.search(r"compute only, \d+ frames a pass over the table: ([0-9.]+) s", out)
    if m:
        compute = float(m.group(1))
    m = re.search(r"numbers only, table built .*?ray table ([0-9.]+)", out)
    build = float(m.group(1)) if m else float("nan")
    return out, compute, frames, build


def fmt_stages(stages):
    return ", ".join(f"{k} {v:.3f} s" for k, v in stages.items())
