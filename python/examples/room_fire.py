"""The paper's room fire from Python: λ(t), the image standard deviation of the view from the
centre door, over the shipped 1 m OpenFOAM run (61 frames, 0–300 s).

    python python/examples/room_fire.py [--out lambda_room_fire.png]

Runs from any folder. With matplotlib installed it plots λ(t) and the mean opacity to
``--out``; without it, it says so and prints the numbers only.
"""
from __future__ import annotations

import argparse
import pathlib
import sys

import sightline

REPO = pathlib.Path(__file__).resolve().parents[2]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="lambda_room_fire.png", help="the plot's file (PNG, SVG, PDF)")
    args = parser.parse_args(argv)

    # The case, the paper's observer (Fig. 3: centre door, 2 m high, viewport 1 m ahead,
    # 2.4 × 1.6 m, 240 × 160 rays) and polystyrene smoke (α_m = 10 m²/g).
    case = sightline.open(REPO / "examples" / "room_fire" / "data")
    camera = sightline.Camera(
        eye=(0.5, 15.0, 2.0),
        look_at=(30.0, 15.0, 2.0),
        viewport_distance_m=1.0,
        viewport_width_m=2.4,
        viewport_height_m=1.6,
        resolution=(240, 160),
    )
    view = case.view(camera, optics=sightline.Optics(preset="polystyrene"))

    # Every frame at once (in parallel, GIL released): λ, mean opacity, obscured fraction.
    series = view.series()
    t, lam, mean = series["time_s"], series["std_opacity"], series["mean_opacity"]
    a = series["summary"]["lambda_max_A"]
    b = series["summary"]["lambda_min_after_A_B"]
    print(f"{case.format} case, {case.cells} cells, {len(t)} frames from {t[0]:g} to {t[-1]:g} s")
    print(" time_s  lambda  mean_opacity")
    for ti, li, mi in zip(t[::6], lam[::6], mean[::6]):
        print(f"{ti:7.1f}  {li:6.4f}  {mi:12.4f}")
    print(f"A: lambda peaks at {a['lambda']:.4f} at t = {a['time_s']:g} s")
    if b is not None:
        print(f"B: lowest lambda after A is {b['lambda']:.4f} at t = {b['time_s']:g} s")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib to get one)")
        return 0

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, lam, label="λ (image standard deviation)")
    ax.plot(t, mean, "--", label="mean opacity")
    ax.plot([a["time_s"]], [a["lambda"]], "o", color="C0")
    ax.annotate("A", (a["time_s"], a["lambda"]), textcoords="offset points", xytext=(4, 6))
    if b is not None:
        ax.plot([b["time_s"]], [b["lambda"]], "o", color="C0")
        ax.annotate("B", (b["time_s"], b["lambda"]), textcoords="offset points", xytext=(4, -14))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("opacity statistics")
    ax.set_title("Room fire seen from the centre door")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
