"""Type stubs of the sightline extension module (``sightline._sightline``).

Units: m, s, m²/g. Images are float32 ``(height, width)``, row 0 at the top of the image; floor
map arrays are ``(ny, nx)``, row 0 at the largest y. Every error is a :class:`SightlineError`
whose message is what the ``sightline`` command prints after ``error: ``.
"""
from __future__ import annotations

import os
from typing import Any, Mapping, Optional, Sequence, Tuple, TypedDict, Union, final

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "SightlineError",
    "__version__",
    "Camera",
    "Optics",
    "Target",
    "FloorMap",
    "Case",
    "Grid",
    "View",
    "FloorMapView",
    "open",
    "inspect",
    "render",
]

_Vec3 = Tuple[float, float, float]
_Path = Union[str, os.PathLike[str]]
_ArrayLike = npt.ArrayLike

class SightlineError(ValueError):
    """A setting that is impossible, data that cannot be read, a case that cannot satisfy the
    plan. The message is the error chain the ``sightline`` command prints."""

class _Stats(TypedDict):
    frame: int
    time_s: float
    mean_opacity: float
    std_opacity: float
    obscured_fraction: float

class _TargetFrame(TypedDict):
    pixels: int
    mean_optical_depth: float
    transmission: float
    visible: Optional[bool]
    visibility_factor: float

class _MapFrame(TypedDict):
    name: str
    target: str
    targets: list[str]
    sees: npt.NDArray[np.float32]
    frame: int
    time_s: float
    x: npt.NDArray[np.float64]
    y: npt.NDArray[np.float64]
    z_m: float
    optical_depth: npt.NDArray[np.float32]
    points: int
    visible_fraction: float
    blocked_fraction: float
    visibility_factor: float

class _Frame(_Stats):
    optical_depth: npt.NDArray[np.float32]
    opacity: npt.NDArray[np.float32]
    visibility_distance_m: Optional[npt.NDArray[np.float32]]
    mean_visibility_m: Optional[float]
    limited_fraction: Optional[float]
    targets: dict[str, _TargetFrame]
    maps: dict[str, _MapFrame]

class _SourceDescription(TypedDict):
    label: str
    units: str
    quantity: str
    location: str
    kind: str

@final
class Camera:
    """A pinhole observer, the scene file's ``[camera]``.

    Give ``look_at`` (a point, m) or ``direction``, and either the viewport plane
    (``viewport_distance_m``, ``viewport_width_m``, ``viewport_height_m``, all three; default
    1 m, 2.4 × 1.6 m) or ``vertical_fov_deg``. ``resolution`` is ``(width, height)``.
    Raises :class:`SightlineError` naming the key (``camera.up``, …) when impossible.
    """

    def __new__(
        cls,
        eye: _Vec3,
        look_at: Optional[_Vec3] = None,
        *,
        direction: Optional[_Vec3] = None,
        up: _Vec3 = (0.0, 0.0, 1.0),
        viewport_distance_m: Optional[float] = None,
        viewport_width_m: Optional[float] = None,
        viewport_height_m: Optional[float] = None,
        vertical_fov_deg: Optional[float] = None,
        resolution: Tuple[int, int] = (240, 160),
    ) -> Camera: ...
    @property
    def eye(self) -> _Vec3:
        """The eye (m)."""
    @property
    def forward(self) -> _Vec3:
        """The unit view direction."""
    @property
    def resolution(self) -> Tuple[int, int]:
        """``(width, height)`` in pixels."""
    @property
    def shape(self) -> Tuple[int, int]:
        """``(height, width)``: the shape of a view's arrays."""
    @property
    def field_of_view_deg(self) -> Tuple[float, float]:
        """Horizontal and vertical full field of view (degrees)."""

@final
class Optics:
    """How smoke dims light, the scene file's ``[optics]`` (paper Eqs. 2–7).

    ``mass_extinction_m2_per_g`` (α_m) or ``preset`` (``"polystyrene"``, ``"fds-default"``,
    ``"universal"``); default 8.7 m²/g. ``density``, ``soot_mass_fraction``, ``extinction``,
    ``soot_density`` name the fields of OpenFOAM/VTK cases (default ``rho`` × ``Ysoot``).
    """

    def __new__(
        cls,
        mass_extinction_m2_per_g: Optional[float] = None,
        *,
        preset: Optional[str] = None,
        soot_yield: Optional[float] = None,
        mass_optical_density_m2_per_g: Optional[float] = None,
        density: Optional[str] = None,
        soot_mass_fraction: Optional[str] = None,
        extinction: Optional[str] = None,
        soot_density: Optional[str] = None,
    ) -> Optics: ...
    @property
    def mass_extinction_m2_per_g(self) -> float:
        """α_m (m²/g)."""
    @property
    def soot_yield(self) -> Optional[float]:
        """Y_s (g/g), if known."""
    @property
    def mass_optical_density_m2_per_g(self) -> Optional[float]:
        """δ_m (m²/g): given or derived from α_m and Y_s (Eq. 6)."""

@final
class Target:
    """A tracked rectangle: a ``[[sign]]`` (``sign=True``, drawn, C = 8) or ``[[target]]``
    (C = 3). Upright, centred at ``centre``, ``width_m`` along the horizontal
    ``width_direction``, ``height_m`` along z. ``normal``: the way its face looks (seen at
    angle θ to it while τ ≤ C·cos θ); ``max_distance_m``: its reading distance head-on."""

    def __new__(
        cls,
        name: str,
        centre: _Vec3,
        width_m: float,
        height_m: float,
        width_direction: _Vec3,
        *,
        sign: bool = False,
        visibility_factor: Optional[float] = None,
        colour: Optional[Tuple[float, float, float]] = None,
        normal: Optional[_Vec3] = None,
        max_distance_m: Optional[float] = None,
    ) -> Target: ...
    @property
    def name(self) -> str: ...
    @property
    def visibility_factor(self) -> float: ...
    @property
    def sign(self) -> bool: ...
    @property
    def centre(self) -> _Vec3: ...

@final
class FloorMap:
    """A floor map, the scene file's ``[[map]]``: observers at height ``z_m``, ``spacing_m``
    apart over ``min_xy``..``max_xy`` (default the domain), looking at target ``target``."""

    def __new__(
        cls,
        name: str,
        target: str,
        z_m: float,
        spacing_m: float = 0.5,
        min_xy: Optional[Tuple[float, float]] = None,
        max_xy: Optional[Tuple[float, float]] = None,
    ) -> FloorMap: ...
    @property
    def name(self) -> str: ...

@final
class Case:
    """An opened case (:func:`open`) or a numpy field on a grid (:meth:`Grid.case`)."""

    @property
    def path(self) -> str: ...
    @property
    def format(self) -> str: ...
    @property
    def times(self) -> npt.NDArray[np.float64]:
        """_Frame times (s) of the source a view uses by default."""
    @property
    def bounds(self) -> Tuple[_Vec3, _Vec3]:
        """Lower and upper corners of the domain (m)."""
    @property
    def cells(self) -> int: ...
    @property
    def meshes(self) -> list[dict[str, Any]]:
        """Rectilinear meshes: ``name``, ``cells``, ``min``, ``max``, ``stretched``."""
    @property
    def polyhedral(self) -> Optional[dict[str, Any]]:
        """The polyhedral mesh: ``cells``, ``faces``, ``points``, ``patches``; or ``None``."""
    @property
    def quantities(self) -> list[dict[str, Any]]:
        """Smoke sources, best first: ``label``, ``units``, ``quantity``, ``location``,
        ``kind``, ``times_s``."""
    @property
    def surfaces(self) -> list[dict[str, str]]:
        """Surfaces rays stop at: ``name``, ``class``."""
    @property
    def warnings(self) -> list[str]: ...
    def report(self) -> dict[str, Any]:
        """The whole description, as ``sightline inspect --json``."""
    def view(
        self,
        camera: Camera,
        optics: Optional[Optics] = None,
        *,
        quantity: Optional[str] = None,
        method: str = "exact",
        step_m: Optional[float] = None,
        targets: Sequence[Target] = (),
        maps: Sequence[FloorMap] = (),
        obscured_threshold: float = 0.5,
        visibility_factor: float = 3.0,
        start_s: Optional[float] = None,
        end_s: Optional[float] = None,
        stride: Optional[int] = None,
        times_s: Optional[Sequence[float]] = None,
        interpolate: bool = False,
    ) -> View:
        """A view from ``camera``; builds the ray table once (GIL released)."""
    def floor_map(
        self,
        target: Target,
        *,
        z_m: float,
        spacing_m: float = 0.5,
        min_xy: Optional[Tuple[float, float]] = None,
        max_xy: Optional[Tuple[float, float]] = None,
        optics: Optional[Optics] = None,
        quantity: Optional[str] = None,
        method: str = "exact",
        step_m: Optional[float] = None,
        start_s: Optional[float] = None,
        end_s: Optional[float] = None,
        stride: Optional[int] = None,
        times_s: Optional[Sequence[float]] = None,
        interpolate: bool = False,
    ) -> FloorMapView:
        """From where on a horizontal plane is ``target`` seen? Lines of sight cast once."""

@final
class Grid:
    """A rectilinear grid for numpy fields: node coordinates per axis (m, increasing) and an
    optional boolean ``solid`` of shape ``(nx, ny, nz)``. Arrays are indexed ``[i, j, k]``."""

    def __new__(
        cls,
        x_edges: _ArrayLike,
        y_edges: _ArrayLike,
        z_edges: _ArrayLike,
        solid: Optional[_ArrayLike] = None,
    ) -> Grid: ...
    @property
    def shape(self) -> Tuple[int, int, int]:
        """Cells per axis ``(nx, ny, nz)``."""
    @property
    def x_edges(self) -> npt.NDArray[np.float64]: ...
    @property
    def y_edges(self) -> npt.NDArray[np.float64]: ...
    @property
    def z_edges(self) -> npt.NDArray[np.float64]: ...
    @property
    def bounds(self) -> Tuple[_Vec3, _Vec3]: ...
    def case(
        self,
        *,
        extinction: Optional[_ArrayLike] = None,
        soot_density: Optional[_ArrayLike] = None,
        density: Optional[_ArrayLike] = None,
        soot_mass_fraction: Optional[_ArrayLike] = None,
        times: Optional[_ArrayLike] = None,
    ) -> Case:
        """A case holding one field: shape ``(nx, ny, nz)`` (cells) or ``(nx+1, ny+1, nz+1)``
        (nodes), optionally with a leading axis of frames at ``times`` (s)."""

@final
class View:
    """A camera on a case (:meth:`Case.view`). Frames by ``t`` (s, nearest) or ``frame``."""

    @property
    def times(self) -> npt.NDArray[np.float64]: ...
    @property
    def shape(self) -> Tuple[int, int]: ...
    @property
    def source(self) -> _SourceDescription: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def target_names(self) -> list[str]: ...
    @property
    def map_names(self) -> list[str]: ...
    @property
    def table_entries(self) -> int: ...
    @property
    def hit_distance(self) -> npt.NDArray[np.float32]:
        """Where each line of sight ends (m), ``(height, width)``."""
    @property
    def hit_class(self) -> npt.NDArray[np.uint8]:
        """0 wall, 1 obstruction, 2 opening, ``(height, width)``."""
    @property
    def clear_scene(self) -> npt.NDArray[np.float32]:
        """The clear scene, linear RGB, ``(height, width, 3)``."""
    def optical_depth(self, t: Optional[float] = None, *, frame: Optional[int] = None) -> npt.NDArray[np.float32]:
        """τ per pixel, float32 ``(height, width)``, row 0 at the top."""
    def opacity(self, t: Optional[float] = None, *, frame: Optional[int] = None) -> npt.NDArray[np.float32]:
        """1 − exp(−τ) per pixel, float32 ``(height, width)``."""
    def stats(self, t: Optional[float] = None, *, frame: Optional[int] = None) -> _Stats:
        """``mean_opacity``, ``std_opacity`` (λ), ``obscured_fraction`` of a frame."""
    def frame(self, t: Optional[float] = None, *, frame: Optional[int] = None) -> _Frame:
        """Everything of a frame: stats, images, visibility distance, targets, maps."""
    def floor_map(self, name: Optional[str] = None, t: Optional[float] = None, *, frame: Optional[int] = None) -> _MapFrame:
        """One of the view's floor maps at a frame, with ``x``/``y`` coordinates."""
    def series(self) -> dict[str, Any]:
        """Every frame in parallel: float64 arrays ``time_s``, ``mean_opacity``,
        ``std_opacity``, ``obscured_fraction``, ``mean_visibility_m``; ``targets``; ``maps``;
        ``summary`` (``summary.json``)."""
    def set_camera(self, camera: Camera) -> None:
        """Moves the observer; rebuilds the camera's table only."""

@final
class FloorMapView:
    """A floor map of one target (:meth:`Case.floor_map`)."""

    @property
    def times(self) -> npt.NDArray[np.float64]: ...
    @property
    def x(self) -> npt.NDArray[np.float64]:
        """x of the columns (m), (nx,)."""
    @property
    def y(self) -> npt.NDArray[np.float64]:
        """y of the rows (m), (ny,), decreasing."""
    @property
    def shape(self) -> Tuple[int, int]: ...
    @property
    def source(self) -> _SourceDescription: ...
    def optical_depth(self, t: Optional[float] = None, *, frame: Optional[int] = None) -> npt.NDArray[np.float32]:
        """τ per point, float32 ``(ny, nx)``; NaN: no data; +inf: blocked."""
    def frame(self, t: Optional[float] = None, *, frame: Optional[int] = None) -> _MapFrame: ...
    def series(self) -> dict[str, npt.NDArray[Any]]:
        """``frame``, ``time_s``, ``visible_fraction``, ``blocked_fraction`` over every frame."""

def open(
    path: _Path,
    *,
    quantity: Optional[str] = None,
    source: Optional[str] = None,
    patches: Optional[Mapping[str, str]] = None,
    missing_mesh_as_clear: bool = False,
    density: Optional[str] = None,
    soot_mass_fraction: Optional[str] = None,
    extinction: Optional[str] = None,
    soot_density: Optional[str] = None,
) -> Case:
    """Opens an FDS ``.smv``, an OpenFOAM case folder, or a VTK file or series."""

def inspect(path: _Path) -> dict[str, Any]:
    """What ``sightline inspect --json`` prints, as a dict."""

def render(scene: _Path, *, threads: Optional[int] = None) -> dict[str, Any]:
    """Runs a scene file as ``sightline render SCENE --quiet``; returns the run summary:
    ``out_dir``, ``frames``, ``source``, ``warnings``, ``table_reused``, ``table_entries``,
    ``stages``, ``report`` (``summary.json``)."""
