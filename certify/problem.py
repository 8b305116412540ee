"""Problem files: read a TOML description of a robot, its controller and its
disturbances, and validate it into immutable objects.

The file's fields are the contract documented in ``docs/problem-file.md``.
Every error names the file, the field, what was expected and what was found;
unknown keys are errors so that a misspelt key is never silently ignored.
"""

from __future__ import annotations

import hashlib
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from certify.errors import GeometryError, ProblemError
from certify.inputs import fail, number, read_bytes, scalar_or_vector, table, text, vector
from certify.layout import seed_cable_points
from certify.robot import tension_model
from certify.shapes import TaskRegion, region_from_table
from certify.vocabulary import (
    DEFAULT_METHOD,
    METHODS,
    SWITCHING,
    MethodName,
    MotionKind,
    SwitchingKind,
)

#: Motions a problem may describe, with the axes (0, 1, 2 = x, y, z) that move.
MOTIONS: dict[str, tuple[int, ...]] = {kind.value: kind.axes for kind in MotionKind}
#: The shallowest depth a vertical motion may be sent to (m): z > 0 below the base.
MIN_DEPTH = 1e-3


@dataclass(frozen=True)
class Robot:
    """A six-cable suspended robot: its platform's mass and inertia, and where the
    cables attach (the seed paper's Fig. 1 and Table I by default).

    The layout is given in one of two forms: the seed's two half-edges
    (``base_half_edge``, ``platform_half_edge``, :mod:`certify.layout`), or the
    six base points and six platform points themselves (``base``, ``platform``;
    cable i joins ``base[i]`` to ``platform[i]``).

    Attributes
    ----------
    mass : float
        Platform mass m (kg).
    inertia : tuple of 3 floats
        Body-frame principal moments of inertia I1, I2, I3 (kg m^2).
    base_half_edge : float or None
        a: the seed's base triangle has edge 2a (m).
    platform_half_edge : float or None
        b: the seed's platform triangle has edge 2b (m).
    gravity : float
        g (m/s^2), acting along +z (z points down).
    base : tuple of 6 points or None
        Base attachment points A_i (m, world frame, z down), one per cable.
    platform : tuple of 6 points or None
        Platform attachment points B_i (m, platform frame), one per cable.
    center_of_mass : point
        The platform's centre of mass in the platform frame (m).
    """

    mass: float
    inertia: tuple[float, float, float]
    base_half_edge: float | None = None
    platform_half_edge: float | None = None
    gravity: float = 9.81
    base: tuple[tuple[float, float, float], ...] | None = None
    platform: tuple[tuple[float, float, float], ...] | None = None
    center_of_mass: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        shortcut = (self.base_half_edge, self.platform_half_edge)
        points = (self.base, self.platform)
        if not ((None not in shortcut and points == (None, None))
                or (None not in points and shortcut == (None, None))):
            raise ValueError("a robot's layout is either base_half_edge and "
                             "platform_half_edge, or base and platform points")

    @property
    def cable_points(self) -> tuple[tuple[tuple[float, float, float], ...],
                                    tuple[tuple[float, float, float], ...]]:
        """(base point, platform point) of each cable, in cable order."""
        if self.base is not None and self.platform is not None:
            return self.base, self.platform
        return seed_cable_points(float(self.base_half_edge),  # type: ignore[arg-type]
                                 float(self.platform_half_edge))  # type: ignore[arg-type]

    @property
    def size(self) -> float:
        """The base's reach (m): the largest horizontal distance of a base point
        from their centroid (2a/√3 for the seed)."""
        base = np.array(self.cable_points[0], dtype=float)[:, :2]
        return float(np.max(np.linalg.norm(base - base.mean(axis=0), axis=1)))

    @property
    def mass_matrix_diagonal(self) -> np.ndarray:
        """Diagonal of M at zero orientation: (m, m, m, I1, I2, I3) (paper, Sec. III.B)."""
        return np.array([self.mass] * 3 + list(self.inertia))


@dataclass(frozen=True)
class Controller:
    """The sliding-mode set-point controller of the paper (Eqs. 12 and 15).

    Attributes
    ----------
    surface_slope : tuple of 6 floats
        λ_i, the slopes of the sliding surfaces s = ẋ + Λ(x − x_d) (1/s).
    reaching_rate : tuple of 6 floats
        η_i, the guaranteed reaching rate ṡ ≥ η (Eq. 16) (units of acceleration).
    """

    surface_slope: tuple[float, ...]
    reaching_rate: tuple[float, ...]


@dataclass(frozen=True)
class Disturbance:
    """Bounds |d_j| ≤ f_j on the disturbance force at the end-effector (N)."""

    force: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def bound(self) -> np.ndarray:
        """The six-vector f of the paper: the force bounds and zero moment bounds."""
        return np.array([*self.force, 0.0, 0.0, 0.0])


@dataclass(frozen=True)
class Motion:
    """Which set-points are asked about, and where the motion starts.

    Attributes
    ----------
    kind : MotionKind
        ``"xy"``: set-points (x_d, y_d) at the start depth z_c = z_0;
        ``"x"``, ``"y"``: motion along one horizontal axis (the paper's Figs. 4
        and 3), the other axes held; ``"z"``: vertical motion (Sec. IV.A);
        ``"xyz"``: set-points (x_d, y_d, z_d) (Fig. 5).
    start : tuple of 3 floats
        (x_0, y_0, z_0), the rest position the motion starts from (m).
    depth_range : tuple of 2 floats
        Set-points of a motion with z are asked about for z_d within this
        (m); default (MIN_DEPTH, inf).
    """

    kind: MotionKind
    start: tuple[float, float, float]
    depth_range: tuple[float, float] = (MIN_DEPTH, float("inf"))

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", MotionKind(self.kind))

    @property
    def axes(self) -> tuple[int, ...]:
        """The axes that move (0, 1, 2 = x, y, z), in set-point order."""
        return self.kind.axes

    @property
    def dimension(self) -> int:
        return len(self.axes)

    @property
    def start_set_point(self) -> np.ndarray:
        """The start as a set-point of this motion: (x_0, y_0) for ``"xy"``."""
        return np.array([self.start[j] for j in self.axes])

    @property
    def depth(self) -> float:
        """z_0: the start depth, held by motions without z (m)."""
        return self.start[2]



@dataclass(frozen=True)
class Switching:
    """The semantics of the switching term, which the bounds must cover.

    Attributes
    ----------
    kind : MotionKind
        ``"ideal"``: ideal sliding, the equivalent control on s = 0 (the paper's
        assumption); ``"boundary_layer"``: sgn(s) replaced by sat(s/φ);
        ``"sampled"``: the law computed every ``sample_time`` seconds and held
        (zero-order hold), which chatters about s = 0.
    layer_width : float or None
        φ (m/s) for ``"boundary_layer"``.
    sample_time : float or None
        T (s) for ``"sampled"``.
    """

    kind: SwitchingKind = SwitchingKind.IDEAL
    layer_width: float | None = None
    sample_time: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", SwitchingKind(self.kind))

    def describe(self) -> str:
        if self.kind == "boundary_layer":
            return f"boundary layer sat(s/φ), φ = {self.layer_width:g} m/s"
        if self.kind == "sampled":
            return f"sampled switching, zero-order hold, T = {self.sample_time:g} s (chatters)"
        return "ideal sliding: equivalent control on s = 0 (no chattering)"


@dataclass(frozen=True)
class TensionLimits:
    """Every cable's tension must stay within [minimum, maximum] during the motion (N).

    ``minimum`` > 0 models a pretension below which a cable sags; ``maximum``
    a winch limit (None: no limit).
    """

    minimum: float = 0.0
    maximum: float | None = None

    @property
    def active(self) -> bool:
        """Whether the limits ask more than plain positive tension."""
        return self.minimum > 0 or self.maximum is not None


@dataclass(frozen=True)
class Requirements:
    """What ``certify check`` enforces.  Every field is optional.

    Attributes
    ----------
    region : Box or Polygon, optional
        A task region that must be certified.
    min_tension : float, optional
        The certified lower bound on every cable's tension over the region (N)
        must reach this.
    disturbance_scale : float, optional
        The largest certified disturbance scale over the region must reach this.
    reaching_rate : float, optional
        The largest certified reaching rate η over the region must reach this.
    area : float, optional
        The certified area (m^2) must reach this.
    """

    region: TaskRegion | None = None
    min_tension: float | None = None
    disturbance_scale: float | None = None
    reaching_rate: float | None = None
    area: float | None = None

    @property
    def needs_region(self) -> bool:
        return any(v is not None for v in
                   (self.min_tension, self.disturbance_scale, self.reaching_rate))


@dataclass(frozen=True)
class Problem:
    """A whole certification problem, as read from one file.

    ``path`` names the file in messages; ``sha256`` is the digest of its bytes.
    """

    name: str
    source: str
    robot: Robot
    controller: Controller
    disturbance: Disturbance
    motion: Motion
    method: MethodName = DEFAULT_METHOD
    requirements: Requirements = field(default_factory=Requirements)
    tension_limits: TensionLimits = field(default_factory=TensionLimits)
    switching: Switching = field(default_factory=Switching)
    path: str = "<memory>"
    sha256: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "method", MethodName(self.method))

    def with_method(self, method: str) -> Problem:
        """The same problem certified with another bound method."""
        if method not in METHODS:
            listed = ", ".join(repr(m) for m in METHODS)
            raise ProblemError(f"{self.path}: method must be one of {listed}, got {method!r}")
        return replace(self, method=method)

    def with_switching(self, switching: Switching) -> Problem:
        """The same problem under other switching semantics."""
        return replace(self, switching=switching)

    def with_reaching_rate(self, eta: float) -> Problem:
        """The same problem with η = ``eta`` (> 0, finite) on every axis."""
        value = number(self.path, "controller.eta", eta, positive=True)
        return replace(self, controller=replace(self.controller, reaching_rate=(value,) * 6))

    def with_force(self, force: tuple[float, float, float]) -> Problem:
        """The same problem with disturbance force bounds ``force`` (three, each ≥ 0)."""
        bound = vector(self.path, "disturbance.force", list(force), 3, nonnegative=True)
        return replace(self, disturbance=Disturbance(bound))  # type: ignore[arg-type]


def shallowest_depth(robot: Robot) -> float:
    """The smallest depth (m) of the platform frame's origin a problem may start at or
    ask about: MIN_DEPTH below the base for the origin, and for the platform's
    points (d = z + h − z_A ≥ MIN_DEPTH), so that every cable pulls upward."""
    return max(MIN_DEPTH, MIN_DEPTH - tension_model(robot).depth_offset)


def _plane_note(shallowest: float) -> str:
    if shallowest == MIN_DEPTH:
        return ""
    return (f"; the platform's points lie {shallowest - MIN_DEPTH:g} m above its origin "
            "and must hang below the base's")


def read_depth_range(where: str, mo: dict[str, Any], kind: str, z0: float,
                     shallowest: float = MIN_DEPTH) -> tuple[float, float]:
    """``[motion] depth_range = [zmin, zmax]``: only for motions with z; zmin at
    least ``shallowest`` (:func:`shallowest_depth`)."""
    if "depth_range" not in mo:
        return (shallowest, float("inf"))
    if 2 not in MOTIONS[kind]:
        raise fail(where, "motion.depth_range", "absent for a motion without z",
                   mo["depth_range"])
    value = mo["depth_range"]
    if not isinstance(value, list) or len(value) != 2:
        raise fail(where, "motion.depth_range", "a [zmin, zmax] pair", value)
    lo = number(where, "motion.depth_range[0]", value[0], positive=True)
    if lo < shallowest:
        raise fail(where, "motion.depth_range[0]", f">= {shallowest:g}" + _plane_note(shallowest),
                   value[0])
    hi = value[1]
    if isinstance(hi, float) and hi == float("inf"):
        hi_value = hi
    else:
        hi_value = number(where, "motion.depth_range[1]", hi, positive=True)
    if not lo <= z0 <= hi_value:
        raise fail(where, "motion.depth_range", f"an interval holding the start depth {z0:g}",
                   value)
    return (lo, hi_value)


def read_switching(where: str, ce: dict[str, Any]) -> Switching:
    """``[certify] switching``, with the width or sample time it needs."""
    kind = text(where, "certify.switching", ce.get("switching", "ideal"), choices=SWITCHING)
    needs = {"boundary_layer": "layer_width", "sampled": "sample_time"}
    for other_kind, key in needs.items():
        if key in ce and kind != other_kind:
            raise fail(where, f"certify.{key}", f"absent unless switching = {other_kind!r}",
                       ce[key])
    if kind in needs and needs[kind] not in ce:
        raise ProblemError(f"{where}: certify.{needs[kind]} is missing; switching = "
                           f"{kind!r} needs it")
    width = (number(where, "certify.layer_width", ce["layer_width"], positive=True)
             if "layer_width" in ce else None)
    period = (number(where, "certify.sample_time", ce["sample_time"], positive=True)
              if "sample_time" in ce else None)
    return Switching(kind, width, period)


_TOP = ("name", "source", "description", "robot", "controller", "disturbance", "motion",
        "certify", "requirements")


def read_robot(where: str, value: Any) -> Robot:
    """``[robot]``: mass, inertia, gravity and the layout in exactly one of its two
    forms (half-edges, or six base and six platform points), checked to be one the
    exact conditions cover (:func:`certify.robot.tension_model`)."""
    r = table(where, "robot", value,
              allowed=("mass", "inertia", "base_half_edge", "platform_half_edge", "gravity",
                       "base", "platform", "center_of_mass"),
              required=("mass", "inertia"))
    shortcut = [k for k in ("base_half_edge", "platform_half_edge") if k in r]
    points = [k for k in ("base", "platform") if k in r]
    if shortcut and points:
        raise fail(where, "robot", "the layout in one form: base_half_edge and "
                   "platform_half_edge, or base and platform points, not both",
                   ", ".join(shortcut + points))
    pair = ("base", "platform") if points else ("base_half_edge", "platform_half_edge")
    table(where, "robot", r, allowed=tuple(r), required=pair)
    layout: dict[str, Any] = {}
    if shortcut:
        layout["base_half_edge"] = number(where, "robot.base_half_edge", r["base_half_edge"],
                                          positive=True)
        layout["platform_half_edge"] = number(where, "robot.platform_half_edge",
                                              r["platform_half_edge"], positive=True)
    else:
        for key in points:
            layout[key] = read_points(where, f"robot.{key}", r[key])
    com = (vector(where, "robot.center_of_mass", r["center_of_mass"], 3)
           if "center_of_mass" in r else (0.0, 0.0, 0.0))
    robot = Robot(
        mass=number(where, "robot.mass", r["mass"], positive=True),
        inertia=vector(where, "robot.inertia", r["inertia"], 3, positive=True),  # type: ignore[arg-type]
        gravity=number(where, "robot.gravity", r.get("gravity", 9.81), positive=True),
        center_of_mass=com, **layout)  # type: ignore[arg-type]
    try:
        tension_model(robot)
    except GeometryError as exc:
        raise ProblemError(f"{where}: {exc.field}: {exc}") from None
    return robot


def read_points(where: str, field_name: str, value: Any) -> tuple[tuple[float, ...], ...]:
    """Six attachment points [[x, y, z], ...] (m), one per cable, in cable order."""
    if not isinstance(value, list) or len(value) != 6:
        raise fail(where, field_name, "a list of 6 points [x, y, z], one per cable", value)
    return tuple(vector(where, f"{field_name}[{i}]", v, 3) for i, v in enumerate(value))


def problem_from_dict(data: dict[str, Any], where: str = "<memory>", sha256: str = "") -> Problem:
    """Validate a parsed TOML document into a :class:`Problem`.

    Parameters
    ----------
    data : dict
        The document, as :func:`tomllib.loads` returns it.
    where : str
        The file name used in error messages.
    """
    table(where, "", data, allowed=_TOP, required=("name", "robot", "controller", "motion"))
    name = text(where, "name", data["name"])
    source = text(where, "source", data.get("source", ""))
    text(where, "description", data.get("description", ""))

    robot = read_robot(where, data["robot"])

    c = table(where, "controller", data["controller"], allowed=("lambda", "eta"),
              required=("lambda", "eta"))
    controller = Controller(
        surface_slope=scalar_or_vector(where, "controller.lambda", c["lambda"], 6, positive=True),
        reaching_rate=scalar_or_vector(where, "controller.eta", c["eta"], 6, positive=True),
    )

    d = table(where, "disturbance", data.get("disturbance", {"force": [0.0, 0.0, 0.0]}),
              allowed=("force",), required=("force",))
    disturbance = Disturbance(
        vector(where, "disturbance.force", d["force"], 3, nonnegative=True))  # type: ignore[arg-type]

    mo = table(where, "motion", data["motion"], allowed=("kind", "start", "depth_range"),
               required=("kind", "start"))
    kind = text(where, "motion.kind", mo["kind"], choices=tuple(MOTIONS))
    start = vector(where, "motion.start", mo["start"], 3)
    shallowest = shallowest_depth(robot)
    if not start[2] >= shallowest:
        raise fail(where, "motion.start[2]", f">= {shallowest:g} (the start depth z0, below "
                   "the base; z points down)" + _plane_note(shallowest), start[2])
    at_rest = tension_model(robot).numerators(np.array(start), np.zeros(2), robot.gravity)
    if np.min(at_rest) < 0:
        cable = int(np.argmin(at_rest)) + 1
        raise fail(where, "motion.start", "a pose where the platform can rest with every "
                   f"cable in tension (inside the static workspace; cable {cable} would have "
                   "to push)", list(start))
    motion = Motion(kind, start,  # type: ignore[arg-type]
                    read_depth_range(where, mo, kind, start[2], shallowest))

    ce = table(where, "certify", data.get("certify", {}),
               allowed=("method", "min_tension", "max_tension", "switching", "layer_width",
                        "sample_time"))
    method = text(where, "certify.method", ce.get("method", DEFAULT_METHOD), choices=METHODS)
    t_min = number(where, "certify.min_tension", ce.get("min_tension", 0.0), nonnegative=True)
    t_max = (number(where, "certify.max_tension", ce["max_tension"], positive=True)
             if "max_tension" in ce else None)
    if t_max is not None and not t_max > t_min:
        raise fail(where, "certify.max_tension", f"> certify.min_tension ({t_min:g})", t_max)
    limits = TensionLimits(t_min, t_max)
    switching = read_switching(where, ce)

    rq = table(where, "requirements", data.get("requirements", {}),
               allowed=("region", "min_tension", "disturbance_scale", "reaching_rate", "area"))
    region = (region_from_table(where, "requirements.region", rq["region"], motion.dimension)
              if "region" in rq else None)

    def optional(key: str, **kw: bool) -> float | None:
        return number(where, f"requirements.{key}", rq[key], **kw) if key in rq else None

    requirements = Requirements(
        region=region,
        min_tension=optional("min_tension", nonnegative=True),
        disturbance_scale=optional("disturbance_scale", nonnegative=True),
        reaching_rate=optional("reaching_rate", positive=True),
        area=optional("area", nonnegative=True),
    )
    if requirements.area is not None and motion.dimension == 3:
        raise ProblemError(
            f"{where}: requirements.area is not defined for an x-y-z motion (its depth "
            "slices have areas, the set has no single one), got "
            f"{requirements.area:g}; remove it, or require a region")
    if requirements.needs_region and region is None:
        raise ProblemError(
            f"{where}: requirements.region is missing; min_tension, disturbance_scale and "
            "reaching_rate are judged over a region")
    return Problem(name=name, source=source, robot=robot, controller=controller,
                   disturbance=disturbance, motion=motion, method=method,
                   tension_limits=limits, switching=switching,
                   requirements=requirements, path=where, sha256=sha256)


def load_problem(path: str | Path) -> Problem:
    """Read and validate the problem file at ``path``.

    Raises
    ------
    ProblemError
        If the file is missing, unreadable, not TOML, or any field is invalid.
    """
    where = str(path)
    raw = read_bytes(path, ProblemError, "a TOML problem file")
    try:
        # utf-8-sig: a byte-order mark, as some editors write one, is not content.
        data = tomllib.loads(raw.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise ProblemError(f"{where}: is not UTF-8 text, expected a TOML problem file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ProblemError(f"{where}: is not valid TOML ({exc})") from None
    except RecursionError:
        raise ProblemError(f"{where}: nests arrays or tables too deeply to be a problem "
                           "file") from None
    return problem_from_dict(data, where, hashlib.sha256(raw).hexdigest())
