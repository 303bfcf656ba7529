"""sightline — what can a person standing here see through the smoke?

Ray-casts lines of sight through the smoke fields of fire-CFD runs (FDS ``.smv``, OpenFOAM
case folders, VTK files and series, or a numpy field on a :class:`Grid`), integrating light
extinction along every ray (Bouguer's law, I/I₀ = exp(−∫α ds)), and gives per frame the
optical depth τ and opacity images, their statistics (mean opacity, the paper's λ), the
line-of-sight visibility distance, targets such as exit signs, and floor maps — as numpy
arrays. A thin front-end over the Rust job of the ``sightline`` command: same numbers, same
error messages, GIL released while rendering.

>>> import sightline
>>> case = sightline.open("examples/room_fire/data")
>>> cam = sightline.Camera(eye=(0.5, 15, 2), look_at=(30, 15, 2), resolution=(240, 160))
>>> view = case.view(cam, optics=sightline.Optics(preset="polystyrene"))
>>> view.optical_depth(t=120.0).shape
(160, 240)

Units: m, s, m²/g (as in scene files). Images are float32 ``(height, width)``, row 0 at the
top. Errors raise :class:`SightlineError` (a ``ValueError``) with the command's message.
"""
from ._sightline import (
    Camera,
    Case,
    FloorMap,
    FloorMapView,
    Grid,
    Optics,
    SightlineError,
    Target,
    View,
    __version__,
    inspect,
    open,
    render,
)

__all__ = [
    "Camera",
    "Case",
    "FloorMap",
    "FloorMapView",
    "Grid",
    "Optics",
    "SightlineError",
    "Target",
    "View",
    "__version__",
    "inspect",
    "open",
    "render",
]
