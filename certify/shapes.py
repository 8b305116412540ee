"""Task regions: the boxes and polygons of set-points a designer asks about.

A task region is what a query is asked *of* ("is this box certified?"), as
opposed to the certified region the bound methods produce.  It is read from a
problem file (``region = { box = [[xmin, xmax], [ymin, ymax]] }`` or
``region = { polygon = [[x, y], ...] }``) or from the command line
(``box:xmin,xmax,ymin,ymax`` or ``polygon:x1,y1;x2,y2;...``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from certify.errors import ProblemError, RegionSyntaxError
from certify.inputs import fail, number, table

if TYPE_CHECKING:
    from shapely.geometry import Polygon as ShapelyPolygon


@dataclass(frozen=True)
class Box:
    """An axis-aligned box of set-points, one ``(lower, upper)`` interval per axis."""

    bounds: tuple[tuple[float, float], ...]

    @property
    def dimension(self) -> int:
        return len(self.bounds)

    @property
    def lower(self) -> np.ndarray:
        return np.array([lo for lo, _ in self.bounds])

    @property
    def upper(self) -> np.ndarray:
        return np.array([hi for _, hi in self.bounds])

    def to_shapely(self) -> ShapelyPolygon:
        """The box as a polygon (2-D boxes; the x-y face of a 3-D one)."""
        import shapely
        (x0, x1), (y0, y1) = self.bounds[:2]
        return shapely.box(x0, y0, x1, y1)

    def describe(self) -> str:
        parts = " x ".join(f"[{lo:g}, {hi:g}]" for lo, hi in self.bounds)
        return f"box {parts}"

    def contains_points(self, points: np.ndarray, tol: float = 1e-12) -> np.ndarray:
        """Whether each point (n, d) lies in the box (boundary included)."""
        pts = np.asarray(points, dtype=float).reshape(-1, self.dimension)
        return np.all((pts >= self.lower - tol) & (pts <= self.upper + tol), axis=1)

    def sample_points(self, count: int = 11) -> np.ndarray:
        """A grid of ``count`` points per axis, corners included: (count^d, d)."""
        axes = [np.linspace(lo, hi, count) for lo, hi in self.bounds]
        return np.stack(np.meshgrid(*axes), -1).reshape(-1, len(axes))

    def as_dict(self) -> dict[str, Any]:
        return {"box": [list(b) for b in self.bounds]}


@dataclass(frozen=True)
class Polygon:
    """A simple polygon of set-points given by its vertices, in order."""

    vertices: tuple[tuple[float, float], ...]

    @property
    def dimension(self) -> int:
        return 2

    def to_shapely(self) -> ShapelyPolygon:
        import shapely
        from shapely.geometry import Polygon as ShapelyPolygon
        return shapely.geometry.polygon.orient(ShapelyPolygon(self.vertices))

    def describe(self) -> str:
        return f"polygon with {len(self.vertices)} vertices"

    def contains_points(self, points: np.ndarray, tol: float = 1e-12) -> np.ndarray:
        """Whether each point (n, 2) lies in the polygon (boundary included)."""
        import shapely
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        return shapely.contains_xy(self.to_shapely().buffer(tol), pts[:, 0], pts[:, 1])

    def sample_points(self, count: int = 41) -> np.ndarray:
        """The vertices and the points of a ``count`` × ``count`` grid over the
        bounding box that lie in the polygon (boundary included)."""
        import shapely
        shape = self.to_shapely()
        xmin, ymin, xmax, ymax = shape.bounds
        g = np.stack(np.meshgrid(np.linspace(xmin, xmax, count),
                                 np.linspace(ymin, ymax, count)), -1).reshape(-1, 2)
        inside = shapely.contains_xy(shape.buffer(1e-12), g[:, 0], g[:, 1])
        return np.vstack([np.asarray(self.vertices, dtype=float), g[inside]])

    def as_dict(self) -> dict[str, Any]:
        return {"polygon": [list(v) for v in self.vertices]}


@dataclass(frozen=True)
class Prism:
    """A polygon of (x_d, y_d) swept over an interval of depths z_d."""

    base: Polygon
    depth: tuple[float, float]

    @property
    def dimension(self) -> int:
        return 3

    @property
    def lower(self) -> np.ndarray:
        x0, y0, _, _ = self.base.to_shapely().bounds
        return np.array([x0, y0, self.depth[0]])

    @property
    def upper(self) -> np.ndarray:
        _, _, x1, y1 = self.base.to_shapely().bounds
        return np.array([x1, y1, self.depth[1]])

    def describe(self) -> str:
        return f"prism: {self.base.describe()} x depth [{self.depth[0]:g}, {self.depth[1]:g}]"

    def contains_points(self, points: np.ndarray, tol: float = 1e-12) -> np.ndarray:
        """Whether each point (n, 3) lies in the prism (boundary included)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        in_depth = (pts[:, 2] >= self.depth[0] - tol) & (pts[:, 2] <= self.depth[1] + tol)
        return in_depth & self.base.contains_points(pts[:, :2], tol)

    def sample_points(self, count: int = 11) -> np.ndarray:
        """The base's sample points at ``count`` depths across the depth interval."""
        xy = self.base.sample_points(count)
        depths = np.linspace(self.depth[0], self.depth[1], count)
        return np.vstack([np.column_stack([xy, np.full(len(xy), z)]) for z in depths])

    def as_dict(self) -> dict[str, Any]:
        return {**self.base.as_dict(), "depth": list(self.depth)}


TaskRegion = Box | Polygon | Prism


def make_box(where: str, field: str, intervals: Any, dimension: int) -> Box:
    """Validate ``intervals`` as ``dimension`` pairs ``[lower, upper]`` with lower < upper."""
    if not isinstance(intervals, list) or len(intervals) != dimension:
        raise fail(where, field, f"a list of {dimension} [lower, upper] pairs", intervals)
    bounds = []
    for i, pair in enumerate(intervals):
        name = f"{field}[{i}]"
        if not isinstance(pair, list) or len(pair) != 2:
            raise fail(where, name, "a [lower, upper] pair", pair)
        lo = number(where, f"{name}[0]", pair[0])
        hi = number(where, f"{name}[1]", pair[1])
        if not lo < hi:
            raise fail(where, name, "an interval with lower < upper", pair)
        bounds.append((lo, hi))
    return Box(tuple(bounds))


def make_polygon(where: str, field: str, points: Any) -> Polygon:
    """Validate ``points`` as the vertices of a simple polygon with positive area."""
    import shapely
    from shapely.geometry import Polygon as ShapelyPolygon
    if not isinstance(points, list) or len(points) < 3:
        raise fail(where, field, "a list of at least 3 [x, y] vertices", points)
    vertices = []
    for i, pt in enumerate(points):
        name = f"{field}[{i}]"
        if not isinstance(pt, list) or len(pt) != 2:
            raise fail(where, name, "an [x, y] pair", pt)
        vertices.append((number(where, f"{name}[0]", pt[0]), number(where, f"{name}[1]", pt[1])))
    if len(vertices) > 3 and vertices[0] == vertices[-1]:
        vertices.pop()
    shape = ShapelyPolygon(vertices)
    # Validity first: a symmetric bow-tie has zero signed area but is self-intersecting.
    if not shape.is_valid and not _collinear(vertices):
        reason = shapely.is_valid_reason(shape)
        raise fail(where, field, f"a simple (not self-intersecting) polygon ({reason})", points)
    if not shape.area > 0:
        raise fail(where, field, "a polygon with positive area", points)
    return Polygon(tuple(vertices))


def _collinear(vertices: list[tuple[float, float]]) -> bool:
    """All vertices on one line: degenerate (zero area) rather than self-intersecting."""
    pts = np.asarray(vertices) - vertices[0]
    return bool(np.linalg.matrix_rank(pts, tol=1e-12 * (1 + np.abs(pts).max())) <= 1)


def region_from_table(where: str, field: str, value: Any, dimension: int = 2) -> TaskRegion:
    """Read ``{ box = ... }`` or ``{ polygon = ... }`` from a problem file."""
    entry = table(where, field, value, allowed=("box", "polygon", "depth"))
    shapes = [k for k in ("box", "polygon") if k in entry]
    if len(shapes) != 1:
        raise fail(where, field, "a table with exactly one of 'box' or 'polygon'", value)
    if "box" in entry:
        if "depth" in entry:
            raise fail(where, f"{field}.depth", "absent with a box (give the depths as its "
                       "third interval)", entry["depth"])
        return make_box(where, f"{field}.box", entry["box"], dimension)
    if dimension == 1:
        raise fail(where, f"{field}.polygon", "absent for a 1-D motion (use box)",
                   entry["polygon"])
    base = make_polygon(where, f"{field}.polygon", entry["polygon"])
    if dimension == 2:
        if "depth" in entry:
            raise fail(where, f"{field}.depth", "absent for a motion without z", entry["depth"])
        return base
    if "depth" not in entry:
        raise ProblemError(f"{where}: {field}.depth is missing; a polygon region of an x-y-z "
                           "motion needs depth = [zmin, zmax]")
    depth = make_box(where, f"{field}.depth", [entry["depth"]], 1).bounds[0]
    return Prism(base, depth)


def _floats(option: str, text: str) -> list[float]:
    try:
        values = [float(t) for t in text.split(",")]
    except ValueError:
        raise RegionSyntaxError(
            f"{option}: expected comma-separated numbers, got {text!r}") from None
    if not all(np.isfinite(values)):
        raise RegionSyntaxError(f"{option}: expected finite numbers, got {text!r}")
    return values


def parse_region(text: str, dimension: int = 2, option: str = "--region") -> TaskRegion:
    """Parse ``box:xmin,xmax,ymin,ymax`` or ``polygon:x1,y1;x2,y2;...``.

    Raises
    ------
    RegionSyntaxError
        Naming the option, what was expected and what was found.
    """
    kind, sep, rest = text.partition(":")
    if not sep or kind not in ("box", "polygon"):
        raise RegionSyntaxError(
            f"{option}: expected 'box:...' or 'polygon:...', got {text!r}")
    try:
        if kind == "box":
            values = _floats(option, rest)
            if len(values) != 2 * dimension:
                raise RegionSyntaxError(
                    f"{option}: a box needs {2 * dimension} numbers "
                    f"(lower,upper per axis), got {len(values)} in {text!r}")
            pairs = [[values[2 * i], values[2 * i + 1]] for i in range(dimension)]
            return make_box(option, "box", pairs, dimension)
        if dimension == 1:
            raise RegionSyntaxError(f"{option}: polygons need a 2-D or 3-D motion, got {text!r}")
        outline, _, depth_text = rest.partition(":")
        points = [_floats(option, p) for p in outline.split(";") if p.strip()]
        base = make_polygon(option, "polygon", points)
        if dimension == 2:
            if depth_text:
                raise RegionSyntaxError(
                    f"{option}: a depth interval needs an x-y-z motion, got {text!r}")
            return base
        depth = _floats(option, depth_text) if depth_text else []
        if len(depth) != 2:
            raise RegionSyntaxError(f"{option}: an x-y-z polygon needs its depths, "
                                    f"'polygon:x1,y1;...:zmin,zmax', got {text!r}")
        return Prism(base, make_box(option, "depth", [depth], 1).bounds[0])
    except ProblemError as exc:
        raise RegionSyntaxError(str(exc)) from None


def parse_point(text: str, dimension: int = 2, option: str = "--point") -> np.ndarray:
    """Parse ``x,y`` (or one number per axis of the motion)."""
    values = _floats(option, text)
    if len(values) != dimension:
        raise RegionSyntaxError(
            f"{option}: expected {dimension} comma-separated numbers, got {text!r}")
    return np.array(values)
