"""Fuzz suite of issue #9, "Nothing unsound, nothing lost".

Mutated and extreme problem files, derived from the shipped ones in
``problems/`` (every motion kind), are fed through ``certify check`` and every
``certify query`` kind, in-process.  Every run must

- exit 0, 1, 2 or 3, never with a traceback; exit 2 prints one ``error:`` line
  on stderr and nothing on stdout, and ``check --json/--junit/--summary``
  then writes no file;
- with ``--json``, print strict JSON (no NaN, no Infinity) whose status agrees
  with the exit code;
- never certify an extreme value where the same file with the value made
  tenfold less extreme (closer to the shipped value) is not certified, and
  refuse a value outside docs/numerics.md's supported range (exit 2, the range
  in the message);
- lose nothing: a key deleted to its documented default, a byte-order mark or
  CRLF line ends, any name give the shipped answer; certifying under a boundary
  layer, sampled switching or tension limits implies certifying without them;
- certify nothing the statics forbid: every set-point an answer certifies (region
  vertices, Chebyshev disc, box corners, projections, task-region vertices) holds
  the platform at rest with every tension within the limits (and within the bounds
  ``margin`` reports) under every disturbance corner, computed here from the
  paper's geometry; a reported largest η or disturbance certifies the file.

The expectations come from docs/numerics.md (its table is parsed here), from
docs/problem-file.md and from the README's exit codes, not from the package.
Bugs the suite found are pinned by ``xfail(strict=True)`` tests (search for
"xfail"); the fuzzed tests step around exactly those inputs.
"""

from __future__ import annotations

import copy
import functools
import itertools
import json
import math
import re
import tomllib
import traceback
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from factories import documented_ranges
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from certify.cli import main

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "problems"
#: The seed robot's shipped problems: the statics oracle below is the paper's geometry
#: (robots with their own layout are tested against their statics in test_layouts.py).
SHIPPED = sorted(PROBLEMS.glob("acc2004-*.toml"))

#: The query kinds fuzzed (max-parameter and min-parameter need --parameter and scan a
#: whole supported range: tests/test_parameter_search.py).
QUERY_KINDS = ("region", "chebyshev", "box", "max-eta", "max-disturbance", "margin",
               "project", "contains")
COMMANDS = ("check", *QUERY_KINDS)
#: x-y-z motions: only the cheap questions (the x-y-z largest box takes seconds);
#: chebyshev and project are refused at once for x-y-z (an `error:`), so they stay.
XYZ_COMMANDS = ("check", "region", "contains", "margin", "chebyshev", "project")
UNBOUNDED_IS_POSITIVE = {"region", "max-eta", "max-disturbance"}
STATUSES = {"certified", "not_certified", "empty", "unbounded", "inconclusive"}
DIMENSION = {"x": 1, "y": 1, "z": 1, "xy": 2, "xyz": 3}
AXES = {"x": (0,), "y": (1,), "z": (2,), "xy": (0, 1), "xyz": (0, 1, 2)}
POINTS = {"x": "0.1", "y": "-0.1", "z": "1.2", "xy": "-0.1,0.05", "xyz": "0.1,0.1,1.2"}

#: Extreme, valid-TOML numbers of issue #9 (written as these literals).
EXTREME_LITERALS = ("0", "-0.0", "5e-324", "1e-308", "1e-300", "1e-3", "1e3", "1e77", "1e155",
                    "1e300", "1.7976931348623157e308", "-1", "nan", "inf", "-inf")

SETTINGS = dict(derandomize=True, deadline=None, database=None, print_blob=False,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow, HealthCheck.data_too_large])


# --------------------------------------------------------------------------- documented ranges


RANGES = documented_ranges()


def range_of(field: str) -> tuple[float, float] | None:
    span = RANGES.get(field)
    return None if span is None else (float(span[0]), float(span[1]))


def range_pattern(field: str) -> str:
    """The range as an `error:` line writes it: ``[0.001, 1e+06]``."""
    lo, hi = RANGES[field]
    return rf"\[{re.escape(lo)}, {re.escape(hi)}\]"


def test_the_documented_ranges_were_read():
    assert len(RANGES) >= 18
    assert range_of("robot.mass") == (1e-3, 1e6)
    assert range_of("motion.depth_range") == (1e-3, 1e3)


# --------------------------------------------------------------------------- TOML documents


class Raw(str):
    """A TOML literal written as is (``nan``, ``1e-3``, ``-0.0``, a date)."""


def toml_key(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else literal(key)


def literal(value: Any) -> str:
    if isinstance(value, Raw):
        return str(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        # TOML basic string: JSON's escapes, and DEL, which TOML wants escaped too.
        return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(value, list):
        return "[" + ", ".join(literal(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{toml_key(k)} = {literal(v)}" for k, v in value.items()) + " }"
    raise TypeError(value)


def render(doc: dict[str, Any]) -> str:
    """Top-level keys first, then one ``[section]`` per table (inner tables inline)."""
    lines = [f"{toml_key(k)} = {literal(v)}" for k, v in doc.items() if not isinstance(v, dict)]
    for key, section in doc.items():
        if isinstance(section, dict):
            lines.append(f"\n[{toml_key(key)}]")
            lines += [f"{toml_key(k)} = {literal(v)}" for k, v in section.items()]
    return "\n".join(lines) + "\n"


Path_ = tuple[str | int, ...]


def get(doc: Any, path: Path_) -> Any:
    for part in path:
        doc = doc[part]
    return doc


def replaced(doc: dict[str, Any], path: Path_, value: Any) -> dict[str, Any]:
    new = copy.deepcopy(doc)
    get(new, path[:-1])[path[-1]] = value
    return new


def deleted(doc: dict[str, Any], path: Path_) -> dict[str, Any]:
    new = copy.deepcopy(doc)
    del get(new, path[:-1])[path[-1]]
    return new


def field_name(path: Path_) -> str:
    """("robot", "inertia", 1) -> "robot.inertia[1]"."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else part)
    return out


def base_field(path: Path_) -> str:
    """The dotted field without indices: "robot.inertia"."""
    return ".".join(p for p in path if isinstance(p, str))


def nodes(doc: Any, path: Path_ = ()) -> list[Path_]:
    """Every key and array element below ``doc``, parents first."""
    out: list[Path_] = []
    items = doc.items() if isinstance(doc, dict) else enumerate(doc) if isinstance(
        doc, list) else ()
    for key, value in items:
        out.append((*path, key))
        out += nodes(value, (*path, key))
    return out


def is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def motion_kind(doc: dict[str, Any]) -> str:
    """The document's motion kind when it names one, else "xy" (for --point)."""
    try:
        kind = doc["motion"]["kind"]
    except (KeyError, TypeError):
        return "xy"
    return kind if isinstance(kind, str) and kind in DIMENSION else "xy"


# --------------------------------------------------------------------------- seeds


def _shipped() -> dict[str, dict[str, Any]]:
    return {p.stem.removeprefix("acc2004-table1-"): tomllib.loads(p.read_text("utf-8"))
            for p in SHIPPED}


def _variants(base: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Shipped problems with the optional fields set, so that they are mutated too."""
    out = {}
    d = copy.deepcopy(base["xy-F3"])
    d["controller"] = {"lambda": [0.1] * 6, "eta": [0.1] * 6}
    d["certify"] = {"method": "phase", "min_tension": 1.0, "max_tension": 500.0}
    out["xy-F3-limits"] = d
    d = copy.deepcopy(base["xy-F0"])
    d["certify"] = {"method": "tight", "switching": "boundary_layer", "layer_width": 0.01}
    out["xy-F0-layer"] = d
    d = copy.deepcopy(base["x-F3"])
    d["certify"] = {"method": "phase", "switching": "sampled", "sample_time": 0.001}
    out["x-F3-sampled"] = d
    d = copy.deepcopy(base["z-F3"])
    d["motion"]["depth_range"] = [0.5, 3.0]
    out["z-F3-depths"] = d
    d = copy.deepcopy(base["xy-F3"])
    d["requirements"]["region"] = {"polygon": [[0.0, 0.0], [0.05, 0.0], [0.05, 0.05],
                                               [0.0, 0.05]]}
    out["xy-F3-polygon"] = d
    d = copy.deepcopy(base["xyz-F0"])
    d["requirements"]["region"] = {"polygon": [[0.0, 0.0], [0.05, 0.0], [0.0, 0.05]],
                                   "depth": [1.0, 1.5]}
    out["xyz-F0-prism"] = d
    return out


SHIPPED_DOCS = _shipped()
SEEDS = {**SHIPPED_DOCS, **_variants(SHIPPED_DOCS)}
SEED_NAMES = tuple(SEEDS)


def commands_for(doc: dict[str, Any]) -> tuple[str, ...]:
    return XYZ_COMMANDS if motion_kind(doc) == "xyz" else COMMANDS


# --------------------------------------------------------------------------- statics oracle
#
# Every set-point certify certifies is reached and held at rest with every cable in
# tension for every constant disturbance |d_j| <= f_j (the equivalent control cancels
# it, so the cables carry -d): the statics W t = (-d - m g e_z, 0) at the set-point must
# give min_tension <= t_i (<= max_tension).  A necessary condition, computed here from
# the paper's geometry (Fig. 1; base edge 2a, platform edge 2b), not from certify.

SQRT3 = math.sqrt(3.0)
CABLES = ((0, 2), (0, 0), (1, 0), (1, 1), (2, 1), (2, 2))


def statics_of(path: Path) -> dict[str, Any]:
    doc = tomllib.loads(path.read_bytes().decode("utf-8-sig"))
    robot, ce = doc["robot"], doc.get("certify", {})
    return {"m": float(robot["mass"]), "g": float(robot.get("gravity", 9.81)),
            "a": float(robot["base_half_edge"]), "b": float(robot["platform_half_edge"]),
            "force": [float(f) for f in doc.get("disturbance", {}).get("force", [0, 0, 0])],
            "start": [float(v) for v in doc["motion"]["start"]],
            "kind": doc["motion"]["kind"], "t_min": float(ce.get("min_tension", 0.0)),
            "t_max": float(ce["max_tension"]) if "max_tension" in ce else None,
            "region": doc.get("requirements", {}).get("region")}


def static_tensions_solved(s: dict[str, Any], p: np.ndarray, d: np.ndarray) -> np.ndarray:
    """W t = (-d - m g e_z, 0): the six cables' forces and moments balance the load."""
    a, b = s["a"], s["b"]
    A = np.array([[a / SQRT3, -a, 0.0], [a / SQRT3, a, 0.0], [-2 * a / SQRT3, 0.0, 0.0]])
    B = np.array([[2 * b / SQRT3, 0.0, 0.0], [-b / SQRT3, b, 0.0], [-b / SQRT3, -b, 0.0]])
    W = np.empty((6, 6))
    for k, (i, j) in enumerate(CABLES):
        v = A[i] - (p + B[j])
        u = v / np.linalg.norm(v)
        W[:3, k], W[3:, k] = u, np.cross(B[j], u)
    w = np.concatenate([-d - np.array([0.0, 0.0, s["m"] * s["g"]]), np.zeros(3)])
    return np.linalg.solve(W, w)


#: n_i of the paper's tension numerators (Eq. 35).
NORMALS = ((SQRT3, -1.0), (0.0, -2.0), (0.0, 2.0), (SQRT3, 1.0), (-SQRT3, -1.0), (-SQRT3, 1.0))


def static_tensions(s: dict[str, Any], p: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The same in closed form (zero orientation), t_i = m q_i N_i / (6 a z) with
    N_i = z n_i.e + (n_i.(x, y) + a) G, e = -d_xy/m, G = g + d_z/m; written so that it
    neither overflows nor turns singular for deep or far set-points."""
    a, b, m = s["a"], s["b"], s["m"]
    x, y, z = (float(c) for c in p)
    A = ((a / SQRT3, -a), (a / SQRT3, a), (-2 * a / SQRT3, 0.0))
    B = ((2 * b / SQRT3, 0.0), (-b / SQRT3, b), (-b / SQRT3, -b))
    e = (-d[0] / m, -d[1] / m)
    G = s["g"] + d[2] / m
    out = []
    for (i, j), (nx, ny) in zip(CABLES, NORMALS, strict=True):
        q_over_z = math.hypot((A[i][0] - B[j][0] - x) / z, (A[i][1] - B[j][1] - y) / z, 1.0)
        N = z * (nx * e[0] + ny * e[1]) + (nx * x + ny * y + a) * G
        out.append(m * q_over_z * N / (6 * a))
    return np.array(out)


def corners(bound: list[float]) -> list[np.ndarray]:
    """The corners of the disturbance box |d_j| <= bound_j."""
    return [np.array(c) for c in set(itertools.product(*[(-f, f) for f in bound]))]


def set_point(s: dict[str, Any], coords: list[float]) -> np.ndarray:
    p = np.array(s["start"], dtype=float)
    for axis, c in zip(AXES[s["kind"]], coords, strict=True):
        p[axis] = c
    return p


def region_vertices(s: dict[str, Any], table: dict[str, Any]) -> list[list[float]]:
    if "box" in table:
        return [list(c) for c in itertools.product(*table["box"])]
    depths = table.get("depth")
    return [[*v, z] for v in table["polygon"] for z in depths] if depths else [
        list(v) for v in table["polygon"]]


def option_region(extra: tuple[str, ...]) -> dict[str, Any] | None:
    """The --region of ``extra`` as a problem-file table."""
    text = next((x.split("=", 1)[1] if "=" in x else extra[i + 1]
                 for i, x in enumerate(extra) if x.startswith("--region")), None)
    if text is None:
        return None
    kind, _, rest = text.partition(":")
    if kind == "box":
        values = [float(t) for t in rest.split(",")]
        return {"box": [values[i:i + 2] for i in range(0, len(values), 2)]}
    outline, _, depth = rest.partition(":")
    table: dict[str, Any] = {"polygon": [[float(t) for t in v.split(",")]
                                         for v in outline.split(";") if v.strip()]}
    if depth:
        table["depth"] = [float(t) for t in depth.split(",")]
    return table


def certified_points(s: dict[str, Any], kind: str, answer: dict[str, Any],
                     task: dict[str, Any] | None) -> list[list[float]]:
    """The set-points a certified (or unbounded) answer claims."""
    if kind == "region":
        if "slices" in answer:
            pts = [[*v, sl["depth"]] for sl in answer["slices"] for pc in sl["pieces"]
                   for v in pc["vertices"]]
            return pts + ([answer["witness"]] if answer.get("witness") else [])
        if "intervals" in answer:
            return [[c] for iv in answer["intervals"] for c in iv if c is not None]
        return [v for pc in answer["pieces"] for v in pc["vertices"]]
    if kind == "chebyshev":
        c, r = answer["center"], answer["radius"]
        return [c] + [[*c[:i], c[i] + sg * r, *c[i + 1:]] for i in range(len(c))
                      for sg in (-1, 1)]
    if kind == "box":
        return [list(c) for c in itertools.product(*zip(answer["lower"], answer["upper"],
                                                        strict=True))]
    if kind == "project":
        return [answer["point"]]
    return region_vertices(s, task) if task is not None else []


def assert_statically_held(s: dict[str, Any], points: list[list[float]],
                           force: list[float], what: str, lower: float | None = None,
                           upper: float | None = None) -> None:
    """Each point is held with tensions in [t_min, t_max] (and in [lower, upper], the
    bounds an answer reports) under every disturbance corner."""
    lo = s["t_min"] if lower is None else max(s["t_min"], lower)
    for coords in points:
        p = set_point(s, coords)
        for d in corners(force):
            t = static_tensions(s, p, d)
            tol = 1e-6 * (np.abs(t).max() + s["m"] * s["g"] + sum(map(abs, force)) + lo)
            assert t.min() >= lo - tol, (f"{what}: set-point {coords} certified, but under "
                                         f"d = {d} cable {t.argmin() + 1} carries {t.min()!r} "
                                         f"N < {lo!r} N")
            hi = min(x for x in (s["t_max"], upper, math.inf) if x is not None)
            assert t.max() <= hi + tol, (f"{what}: set-point {coords} certified, but under "
                                         f"d = {d} cable {t.argmax() + 1} carries {t.max()!r} "
                                         f"N > {hi!r} N")


def test_the_statics_oracle():
    s = statics_of(PROBLEMS / "acc2004-table1-xy-F3.toml")
    t = static_tensions(s, np.array([0.0, 0.0, 1.0]), np.zeros(3))
    # Under the base's centroid with no disturbance each cable carries m g q_i / (6 z)
    # (q_i its length): the closed form t_i = m q_i N_i / (6 a z), N_i = a g.
    a, b = 0.4728, 0.1485
    A = [(a / SQRT3, -a), (a / SQRT3, a), (-2 * a / SQRT3, 0.0)]
    B = [(2 * b / SQRT3, 0.0), (-b / SQRT3, b), (-b / SQRT3, -b)]
    q = [math.hypot(A[i][0] - B[j][0], A[i][1] - B[j][1], 1.0) for i, j in CABLES]
    assert t == pytest.approx([11.68 * 9.81 * qi / 6 for qi in q], rel=1e-12)
    # The closed form is the statics W t = w: both agree anywhere below the base.
    for p, d in (((0.1, -0.2, 0.7), (3.0, -3.0, 1.0)), ((-0.3, 0.05, 2.0), (0.0, 5.0, -2.0)),
                 ((0.0, 0.3, 0.2), (-1.0, 0.0, 0.0))):
        assert static_tensions(s, np.array(p), np.array(d)) == pytest.approx(
            static_tensions_solved(s, np.array(p), np.array(d)), rel=1e-9, abs=1e-9)
    assert_statically_held(s, [[0.0, 0.0], [0.05, 0.05]], s["force"], "shipped")
    with pytest.raises(AssertionError, match="certified, but"):
        assert_statically_held(s, [[1.0, 0.0]], s["force"], "outside the base")
    with pytest.raises(AssertionError, match="certified, but"):
        assert_statically_held({**s, "t_max": 5.0}, [[0.0, 0.0]], s["force"], "max")


#: The shallowest depth a set-point may have (docs/problem-file.md: depth_range's
#: default and smallest value).
SHALLOWEST = 1e-3


def start_below_the_shallowest(path: Path) -> bool:
    """Known bug (test_a_start_at_the_base_plane_is_not_certified_from_overflow): a start
    depth below 1e-3 is accepted for motions without z, and tensions overflow to inf."""
    s = statics_of(path)
    return s["start"][2] < SHALLOWEST


def assert_answer_sound(path: Path, kind: str, answer: dict[str, Any],
                        extra: tuple[str, ...]) -> None:
    if answer["status"] not in ("certified", "unbounded") or start_below_the_shallowest(path):
        return
    s = statics_of(path)
    task = option_region(extra) or s["region"]
    if kind in ("chebyshev", "box", "project") and answer["status"] != "certified":
        return
    points = certified_points(s, kind, answer, task)
    force = answer["force"] if kind == "max-disturbance" and answer.get("force") else s["force"]
    lower = answer.get("min_tension") if kind == "margin" else None
    upper = answer.get("max_tension") if kind == "margin" else None
    assert_statically_held(s, points, force, f"query {kind} {path} {' '.join(extra)}",
                           lower, upper)


# --------------------------------------------------------------------------- running the CLI


class Dirs:
    """Fresh folders for the files of each run (hypothesis runs many examples per test)."""

    def __init__(self, factory: pytest.TempPathFactory):
        self.factory = factory

    def new(self) -> Path:
        return self.factory.mktemp("fuzz", numbered=True)


@pytest.fixture(scope="module")
def dirs(tmp_path_factory: pytest.TempPathFactory) -> Dirs:
    return Dirs(tmp_path_factory)


def write(folder: Path, content: str | bytes | dict[str, Any]) -> Path:
    path = folder / "problem.toml"
    if isinstance(content, dict):
        content = render(content)
    if isinstance(content, str):
        content = content.encode("utf-8")
    path.write_bytes(content)
    return path


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    """main(argv) with its exit code and output; an exception escaping main is what the
    console script would print as a traceback, so it is reported as one."""
    try:
        code = main(list(argv))
    except Exception as exc:
        out, err = capsys.readouterr()
        return -1, out, err + "Traceback (most recent call last):\n" + "".join(
            traceback.format_exception(exc))
    out, err = capsys.readouterr()
    return code, out, err


def _no_constant(name: str) -> Any:
    raise ValueError(f"JSON holds {name}")


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"JSON holds {text}, not a finite double")
    return value


def strict_json(text: str) -> Any:
    """json.loads refusing NaN, Infinity and numbers that overflow a double."""
    return json.loads(text, parse_constant=_no_constant, parse_float=_finite_float)


def assert_well_behaved(code: int, out: str, err: str, argv: tuple[str, ...] = ()) -> None:
    where = f"{' '.join(argv)}\nexit {code}\nstdout: {out[:2000]}\nstderr: {err[:4000]}"
    assert "Traceback" not in out and "Traceback" not in err, where
    assert code in (0, 1, 2, 3), where
    if code == 2:
        assert out == "", where
        lines = err.splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: "), where
    else:
        assert not any(line.startswith("error: ") for line in err.splitlines()), where


def assert_no_non_finite_words(text: str, argv: tuple[str, ...]) -> None:
    """Text output writes ∞ for an unbounded end and - for a value that does not exist
    (docs/numerics.md), never nan or inf."""
    found = re.search(r"(?i)(?<![\w.])[-+]?(nan|inf|infinity)(?![\w])", text)
    assert found is None, f"{' '.join(argv)} printed {found.group()!r}:\n{text[:2000]}"


def error_line(err: str) -> str:
    return err.strip().splitlines()[-1]


def assert_refused(result: tuple[int, str, str], *patterns: str) -> None:
    code, out, err = result
    assert code == 2, f"exit {code}, expected 2\nstdout: {out[:1500]}\nstderr: {err[:1500]}"
    line = error_line(err)
    for pattern in patterns:
        assert re.search(pattern, line), f"{pattern!r} not in {line!r}"


def query(capsys, kind: str, path: Path, doc: dict[str, Any], *, as_json: bool = True,
          extra: tuple[str, ...] = ()) -> tuple[int, str, str]:
    """``certify query KIND PATH`` with every property checked."""
    argv = ("query", kind, str(path), *extra)
    if kind == "project":
        argv += ("--point", POINTS[motion_kind(doc)])
    if as_json:
        argv += ("--json",)
    code, out, err = run(capsys, *argv)
    assert_well_behaved(code, out, err, argv)
    if not as_json and code != 2 and not start_below_the_shallowest(path):
        assert_no_non_finite_words(out, argv)
    if as_json and code == 3 and out == "" and err.startswith("inconclusive: "):
        # Known bug (test_an_inconclusive_answer_is_json_too): a NumericalError prints
        # its line on stderr and no JSON on stdout.
        return code, out, err
    if as_json and code != 2:
        answer = strict_json(out)
        assert isinstance(answer, dict), out
        status = answer["status"]
        assert status in STATUSES, status
        expected = (0 if status == "certified"
                    or (status == "unbounded" and kind in UNBOUNDED_IS_POSITIVE)
                    else 3 if status == "inconclusive" else 1)
        assert code == expected, f"{argv}: status {status} with exit {code}\n{out[:2000]}"
        if kind == "contains":
            assert answer["certified"] is (code == 0), out[:2000]
        assert_answer_sound(path, kind, answer, extra)
        if kind in ("max-eta", "max-disturbance") and status == "certified":
            assert_certified_at_the_value(capsys, path, kind, answer, extra)
    return code, out, err


def assert_certified_at_the_value(capsys, path: Path, kind: str, answer: dict[str, Any],
                                  extra: tuple[str, ...]) -> None:
    """The largest η or disturbance reported keeps the region certified: the same file
    with that value is certified.  (An "unbounded" answer is not checked here: it is
    reported at a search ceiling below the supported range, a known bug, see
    test_an_unbounded_max_eta_holds_for_every_supported_eta and its sibling.)"""
    doc = tomllib.loads(path.read_bytes().decode("utf-8-sig"))
    if kind == "max-eta":
        field, value = "controller.eta", answer["eta"]
        doc["controller"]["eta"] = value
        values = [value]
    else:
        field, values = "disturbance.force", answer["force"]
        doc["disturbance"] = {"force": values}
    lo, hi = range_of(field)  # type: ignore[misc]
    if not all(lo <= v <= hi for v in values):
        return
    again = path.parent / f"at-{kind}.toml"
    again.write_text(render(doc), encoding="utf-8")
    argv = ("query", "contains", str(again), *extra, "--json")
    code, out, err = run(capsys, *argv)
    assert_well_behaved(code, out, err, argv)
    assert code == 0, f"{kind} {answer.get('eta') or answer.get('force')} reported, but the " \
                      f"file with it is not certified:\n{out[:1500]}{err[:500]}"


def check(capsys, path: Path, folder: Path, extra: tuple[str, ...] = ()) -> tuple[int, str, str]:
    """``certify check PATH --json F --junit F --summary F`` with every property checked."""
    out_dir = folder / "out"
    files = {"--json": out_dir / "check.json", "--junit": out_dir / "junit.xml",
             "--summary": out_dir / "summary.md"}
    argv = ("check", str(path), *(a for kv in files.items() for a in (kv[0], str(kv[1]))),
            *extra)
    code, out, err = run(capsys, *argv)
    assert_well_behaved(code, out, err, argv)
    tiny = code != 2 and start_below_the_shallowest(path)
    if not tiny:
        assert_no_non_finite_words(out, argv)
    if code == 2:
        assert not out_dir.exists() or not any(out_dir.iterdir()), \
            f"exit 2 but wrote {sorted(out_dir.iterdir())}: {err}"
    elif code in (0, 1) or files["--json"].exists():
        assert all(f.exists() for f in files.values()), (code, err)
        verdict = strict_json(files["--json"].read_text(encoding="utf-8"))
        assert verdict["exit_code"] == code, verdict
        ET.fromstring(files["--junit"].read_bytes())
        if not tiny:
            assert_no_non_finite_words(files["--summary"].read_text(encoding="utf-8"), argv)
    if code == 0 and not tiny and (s := statics_of(path))["region"] is not None:
        assert_statically_held(s, region_vertices(s, s["region"]), s["force"],
                               f"check {path}")
    return code, out, err


def certified(capsys, command: str, doc: dict[str, Any], dirs: Dirs,
              extra: tuple[str, ...] = ()) -> int:
    """The exit code of ``check`` or ``query contains`` on ``doc`` (0: certified)."""
    folder = dirs.new()
    path = write(folder, doc)
    if command == "check":
        return check(capsys, path, folder, extra)[0]
    return query(capsys, "contains", path, doc, extra=extra)[0]


def run_command(capsys, command: str, doc: dict[str, Any] | bytes, dirs: Dirs, *,
                as_json: bool = True, extra: tuple[str, ...] = ()) -> tuple[int, str, str]:
    folder = dirs.new()
    path = write(folder, doc)
    shape = doc if isinstance(doc, dict) else {}
    if command == "check":
        return check(capsys, path, folder, extra)
    return query(capsys, command, path, shape, as_json=as_json, extra=extra)


@functools.cache
def seed_exit(seed: str, command: str) -> int:
    """The exit code of ``command`` on an unmutated seed (outside capsys: no capture)."""
    import contextlib
    import io
    import tempfile

    with tempfile.TemporaryDirectory() as tmp, contextlib.redirect_stdout(io.StringIO()), \
            contextlib.redirect_stderr(io.StringIO()):
        path = write(Path(tmp), SEEDS[seed])
        argv = ["check", str(path)] if command == "check" else ["query", command, str(path)]
        if command == "project":
            argv += ["--point", POINTS[motion_kind(SEEDS[seed])]]
        return main(argv)


@pytest.mark.parametrize("seed", SEED_NAMES)
def test_every_seed_is_certified(seed):
    """The base of the monotonicity properties: each seed passes its own check and
    its requirement region is certified."""
    assert seed_exit(seed, "check") == 0
    assert seed_exit(seed, "contains") == 0


# --------------------------------------------------------------------------- extreme numbers


def numeric_paths(doc: dict[str, Any]) -> list[Path_]:
    return [p for p in nodes(doc) if is_number(get(doc, p))]


def less_extreme(value: float, shipped: float) -> float | None:
    """``value`` made tenfold less extreme: of value/10 and value*10 the one closer to
    the shipped value, when it is closer."""
    if not math.isfinite(value) or value == 0:
        return None
    best = min((value / 10, value * 10), key=lambda w: abs(w - shipped))
    return best if abs(best - shipped) < abs(value - shipped) else None


@st.composite
def numeric_mutations(draw, commands: tuple[str, ...]):
    seed = draw(st.sampled_from([s for s in SEED_NAMES
                                 if set(commands) & set(commands_for(SEEDS[s]))]))
    doc = SEEDS[seed]
    path = draw(st.sampled_from(numeric_paths(doc)))
    field = base_field(path)
    boundary = []
    if (span := range_of(field)) is not None:
        boundary = [repr(v) for v in (span[0], span[1], math.nextafter(span[0], -math.inf),
                                      math.nextafter(span[1], math.inf))]
    text = draw(st.sampled_from([*EXTREME_LITERALS, *boundary]))
    command = draw(st.sampled_from([c for c in commands if c in commands_for(doc)]))
    method = draw(st.sampled_from([None, None, "paper", "tight", "phase"]))
    return seed, path, text, command, method


def _numeric_case(capsys, dirs, seed, path, text, command, method, as_json=True):
    doc = SEEDS[seed]
    shipped = float(get(doc, path))
    value = float(text)
    field = base_field(path)
    name = field_name(path)
    extra = ("--method", method) if method else ()
    mutated = replaced(doc, path, Raw(text))
    code, out, err = run_command(capsys, command, mutated, dirs, as_json=as_json, extra=extra)
    span = range_of(field)
    deepest = path == ("motion", "depth_range", 1) and value == math.inf
    if not math.isfinite(value) and not deepest:
        assert_refused((code, out, err), re.escape(name), "finite")
    elif span is not None and math.isfinite(value) and not span[0] <= value <= span[1]:
        assert_refused((code, out, err), re.escape(name), "supported range",
                       range_pattern(field))
    # No false certification: certified here implies certified tenfold closer to the
    # shipped value.
    if command in ("check", "contains") and code == 0:
        closer = less_extreme(value, shipped)
        if closer is not None:
            again = certified(capsys, command, replaced(doc, path, closer), dirs, extra)
            assert again == 0, (f"{seed}: {name} = {text} certified by {command}, "
                                f"{name} = {closer!r} is not (exit {again})")


@pytest.mark.parametrize(("command", "examples"),
                         [("check", 6), ("contains", 40), ("region", 20), ("chebyshev", 10),
                          ("box", 12), ("max-eta", 12), ("max-disturbance", 15),
                          ("margin", 25), ("project", 15)])
def test_extreme_numbers(capsys, dirs, command, examples):
    @settings(max_examples=examples, **SETTINGS)
    @given(case=numeric_mutations((command,)), as_json=st.booleans())
    def inner(case, as_json):
        _numeric_case(capsys, dirs, *case, as_json=as_json or command in ("check", "contains"))

    inner()


# A value <= 0, or an infinite one, outside a field's supported range is refused with
# the range docs/numerics.md promises ("one `error:` line naming the file, the field, the
# range and the value").
NO_RANGE = [("x-F3", ("robot", "mass"), "0"), ("x-F3", ("robot", "mass"), "-1"),
            ("xy-F3", ("robot", "gravity"), "-0.0"),
            ("xy-F3", ("controller", "lambda"), "-1"),
            ("xy-F3", ("disturbance", "force", 0), "-1"),
            ("xy-F3", ("robot", "inertia", 1), "0"),
            ("xyz-F0", ("motion", "depth_range", 0), "0"),
            ("x-F3", ("robot", "mass"), "inf"),
            ("xy-F3", ("disturbance", "force", 1), "-inf")]


@pytest.mark.parametrize(("seed", "path", "text"), NO_RANGE,
                         ids=[f"{field_name(p)}={t}" for _, p, t in NO_RANGE])
def test_values_outside_the_range_name_it(capsys, dirs, seed, path, text):
    field = base_field(path)
    result = run_command(capsys, "check", replaced(SEEDS[seed], path, Raw(text)), dirs)
    assert_refused(result, re.escape(field_name(path)), "supported range",
                   range_pattern(field))


# --------------------------------------------------------------------------- the range's corners

#: Fields whose effect has a known direction: making the value tenfold less extreme
#: toward this side cannot lose a certificate (more disturbance, a faster reaching
#: rate, a higher minimum or a lower maximum tension, a higher requirement only shrink
#: what is certified or asked).
EASIER = {"disturbance.force": 0.1, "controller.eta": 0.1, "certify.min_tension": 0.1,
          "certify.max_tension": 10.0, "requirements.min_tension": 0.1,
          "requirements.disturbance_scale": 0.1, "requirements.reaching_rate": 0.1}


def in_range(draw, field: str, path: Path_) -> float:
    lo, hi = range_of(field)  # type: ignore[misc]
    if path == ("motion", "start", 2):
        lo = 1e-3
    choice = draw(st.sampled_from(("lo", "hi", "log", "log")))
    if choice == "lo":
        return lo
    if choice == "hi":
        return hi
    if lo < 0:
        return draw(st.sampled_from((-1.0, 1.0))) * 10 ** draw(st.floats(-3, math.log10(hi)))
    return 10 ** draw(st.floats(math.log10(lo) if lo > 0 else -12, math.log10(hi)))


@st.composite
def range_corners(draw):
    seed = draw(st.sampled_from(SEED_NAMES))
    doc = copy.deepcopy(SEEDS[seed])
    if draw(st.booleans()):
        doc.setdefault("certify", {})["max_tension"] = 1e7
    ranged = [p for p in numeric_paths(doc) if range_of(base_field(p)) is not None]
    paths = draw(st.lists(st.sampled_from(ranged), min_size=1, max_size=4, unique=True))
    for path in paths:
        doc = replaced(doc, path, in_range(draw, base_field(path), path))
    command = draw(st.sampled_from(("contains", "margin") if motion_kind(doc) == "xyz"
                                   else COMMANDS))
    return seed, doc, paths, command


@settings(max_examples=12, **SETTINGS)
@given(case=range_corners())
def test_values_at_the_ends_of_the_supported_ranges(capsys, dirs, case):
    """Inside the ranges every answer is a number or a status, never a traceback or a
    non-finite value, and every set-point it certifies is held in statics."""
    seed, doc, paths, command = case
    code = run_command(capsys, command, doc, dirs)[0]
    if code != 0 or command not in ("check", "contains"):
        return
    for path in paths:
        factor = EASIER.get(base_field(path))
        value = get(doc, path) * (factor or 1.0)
        lo, hi = range_of(base_field(path))  # type: ignore[misc]
        if factor is not None and get(doc, path) != 0 and lo <= value <= hi:
            easier = replaced(doc, path, value)
            assert certified(capsys, command, easier, dirs) == 0, (
                f"{seed} {[(field_name(p), get(doc, p)) for p in paths]}: certified, but not "
                f"with {field_name(path)} = {get(easier, path)!r}")


# --------------------------------------------------------------------------- search ceilings


def _with(seed: str, **changes: Any) -> dict[str, Any]:
    """A seed with dotted fields changed: _with("z-F0", **{"robot.gravity": 1000.0})."""
    doc = copy.deepcopy(SEEDS[seed])
    for dotted, value in changes.items():
        *parents, key = dotted.split(".")
        table = doc
        for part in parents:
            table = table.setdefault(part, {})
        table[key] = value
    return doc


def test_an_unbounded_max_eta_holds_for_every_supported_eta(capsys, dirs):
    doc = _with("z-F0", **{"robot.gravity": 1000.0})      # both within the supported ranges
    out = run_command(capsys, "max-eta", doc, dirs)[1]
    if strict_json(out)["status"] == "unbounded":
        # Then any supported η keeps the requirement region certified ...
        assert certified(capsys, "contains", _with("z-F0", **{"robot.gravity": 1000.0,
                                                              "controller.eta": 2000.0}),
                         dirs) == 0
    # ... and check does not pass a reaching rate the file cannot have.
    passed = certified(capsys, "check", _with("z-F0", **{"robot.gravity": 1000.0,
                                                          "requirements.reaching_rate": 2000.0}),
                       dirs)
    assert passed != 0


def test_an_unbounded_max_disturbance_holds_for_every_supported_force(capsys, dirs):
    doc = _with("x-F3", **{"robot.mass": 1e6})
    out = run_command(capsys, "max-disturbance", doc, dirs)[1]
    if strict_json(out)["status"] == "unbounded":
        assert certified(capsys, "contains", _with(
            "x-F3", **{"robot.mass": 1e6, "disturbance.force": [1e6, 0.0, 0.0]}), dirs) == 0
    passed = certified(capsys, "check", _with(
        "x-F3", **{"robot.mass": 1e6, "requirements.disturbance_scale": 1e6}), dirs)
    assert passed != 0


# --------------------------------------------------------------------------- a start at z = 0


@pytest.mark.parametrize("depth", ["1e-300", "5e-324"])
def test_a_start_at_the_base_plane_is_not_certified_from_overflow(capsys, dirs, depth):
    doc = replaced(SEEDS["xy-F3"], ("motion", "start", 2), Raw(depth))
    code, out, _ = run_command(capsys, "check", doc, dirs)
    # docs/numerics.md: "Nothing is ever certified from a non-finite row": refused (2) or
    # inconclusive (3), and text output never writes inf.
    assert code in (2, 3), out
    assert_no_non_finite_words(out, ("check",))


# --------------------------------------------------------------------------- region margins


def box_seeds() -> list[str]:
    return [s for s in SEED_NAMES if "box" in SEEDS[s]["requirements"]["region"]]


def region_margin(capsys, doc: dict[str, Any], dirs: Dirs) -> float | None:
    """How far the requirement region clears the certified boundary, as ``contains``
    reports it (its clearance when certified, else -violation), checked to be the
    region margin ``check`` reports."""
    answer = strict_json(run_command(capsys, "contains", doc, dirs)[1])
    violation = answer["violation"]
    margin = answer["clearance"] if answer["certified"] else (
        None if violation is None else -violation)
    folder = dirs.new()
    report = folder / "check.json"
    run(capsys, "check", str(write(folder, doc)), "--json", str(report))
    checked = strict_json(report.read_text(encoding="utf-8"))
    rows = [r for c in checked["problems"] for r in c["requirements"]
            if r["name"] == "region"]
    assert [r["margin"] for r in rows] == [margin]
    return margin


@pytest.mark.parametrize("seed", box_seeds())
def test_the_region_margin_is_a_distance_to_the_boundary(capsys, dirs, seed):
    """The region margin M (contains: its clearance; check: "the distance by which
    the region clears the certified boundary"): the box grown
    by M / sqrt(d) on every side (points within M of the region) is still certified."""
    doc = SEEDS[seed]
    margin = region_margin(capsys, doc, dirs)
    assert margin is not None and margin >= 0
    box = doc["requirements"]["region"]["box"]
    grow = margin / math.sqrt(len(box)) * (1 - 1e-6)
    grown = replaced(doc, ("requirements", "region", "box"),
                     [[lo - grow, hi + grow] for lo, hi in box])
    assert certified(capsys, "contains", grown, dirs) == 0, (margin, grown["requirements"])


def test_no_margin_is_measured_to_an_empty_set(capsys, dirs):
    # Disturbances no reaching rate can overcome: nothing is certified.
    doc = replaced(SEEDS["xy-F3"], ("disturbance", "force"), [60.0, 60.0, 0.0])
    out = run_command(capsys, "region", doc, dirs)[1]
    assert strict_json(out)["status"] == "empty"
    assert region_margin(capsys, doc, dirs) is None


# --------------------------------------------------------------------------- empty but certified


def _degenerate_z() -> dict[str, Any]:
    """z motion, Fz = 3 N, at the ends of three supported ranges: g = 0.01 m/s^2 cannot
    hold the platform against an upward 3 N (G = g - 3/m < 0 at rest), so nothing is
    certified; rounding in the rows (lambda^2 (z0 - zd) ~ 1e11) leaves an inverted
    interval [1000.0000000024686, 1000]."""
    return _with("z-F3", **{"robot.gravity": 0.01, "controller.lambda": 1e4,
                            "motion.start": [0.0, 0.0, 1000.0]})


def test_the_degenerate_z_problem_is_empty_where_it_is_exact(capsys, dirs):
    for command in ("chebyshev", "box"):
        out = run_command(capsys, command, _degenerate_z(), dirs)[1]
        assert strict_json(out)["status"] == "empty", command
    s = statics_of(write(dirs.new(), _degenerate_z()))
    with pytest.raises(AssertionError, match="certified, but"):
        assert_statically_held(s, [[1000.0]], s["force"], "the start")


@pytest.mark.parametrize("command", ["region", "project"])
def test_an_empty_set_is_not_certified_by_rounding(capsys, dirs, command):
    doc = _degenerate_z()
    folder = dirs.new()
    path = write(folder, doc)
    argv = ("query", command, str(path), "--point", "1000", "--json")
    code, out, err = run(capsys, *argv)
    assert_well_behaved(code, out, err, argv)
    answer = strict_json(out)
    assert code != 0 and answer["status"] != "certified", answer


# --------------------------------------------------------------------------- --json and exit 3


@pytest.mark.parametrize("region", ["box:0,0.05,0,0.05,1.0,1e300",
                                    "polygon:0,0;0.05,0;0,0.05:1.0,1e300"])
def test_an_inconclusive_answer_is_json_too(capsys, region):
    argv = ("query", "contains", str(PROBLEMS / "acc2004-table1-xyz-F0.toml"), "--region",
            region, "--json")
    code, out, err = run(capsys, *argv)
    assert_well_behaved(code, out, err, argv)
    assert code == 3, (code, out, err)
    assert strict_json(out)["status"] == "inconclusive"


# --------------------------------------------------------------------------- wrong types


def wrong_values(value: Any, path: Path_) -> list[Any]:
    """Values of another type than ``value`` can take at ``path``."""
    scalars: list[Any] = ["0.1", True, {"value": 0.1}, Raw("1979-05-27T07:32:00Z"),
                          Raw("07:32:00")]
    if is_number(value):
        return [*scalars, [value], [[value]], []]
    if isinstance(value, str):
        return [1, 0.5, True, [value], {"value": value}, Raw("1979-05-27")]
    if isinstance(value, dict):
        return ["table", 1.0, False, [1.0, 2.0], [value]]
    assert isinstance(value, list)
    if path[-1] == "polygon":
        lengths = [0, 1, 2]         # at least three vertices, any number above
    else:
        allowed = {6} if path[-1] in ("lambda", "eta") else {len(value)}
        lengths = [n for n in (0, 1, len(value) - 1, len(value) + 1, 7) if n not in allowed
                   and n >= 0]
    first = value[0] if value else 0.0
    out = ["list", 1.0, True, {"value": value}, [value], [[value]]]
    out += [(value * 8)[:n] if value else [first] * n for n in lengths]
    if value and is_number(value[0]):
        out.append(["x", *value[1:]])
    return out


TYPE_CASES = [(seed, path) for seed, doc in SEEDS.items() for path in nodes(doc)]


@settings(max_examples=140, **SETTINGS)
@given(data=st.data())
def test_wrong_types_are_bad_input(capsys, dirs, data):
    seed, path = data.draw(st.sampled_from(TYPE_CASES))
    doc = SEEDS[seed]
    value = data.draw(st.sampled_from(wrong_values(get(doc, path), path)))
    command = data.draw(st.sampled_from(commands_for(doc)))
    mutated = replaced(doc, path, value)
    result = run_command(capsys, command, mutated, dirs)
    # Every error names the file and the field (docs/problem-file.md).
    assert_refused(result, r"problem\.toml: ", re.escape(base_field(path)))


# --------------------------------------------------------------------------- deleted keys

REQUIRED = {("name",), ("robot",), ("controller",), ("motion",), ("robot", "mass"),
            ("robot", "inertia"), ("robot", "base_half_edge"), ("robot", "platform_half_edge"),
            ("controller", "lambda"), ("controller", "eta"), ("disturbance", "force"),
            ("motion", "kind"), ("motion", "start")}
#: Keys whose documented default is the value (or absence) given below.
DEFAULTS: dict[Path_, Any] = {
    ("source",): "", ("description",): "", ("robot", "gravity"): 9.81,
    ("disturbance",): {"force": [0.0, 0.0, 0.0]}, ("certify", "method"): "phase",
    ("certify", "min_tension"): 0.0, ("certify", "switching"): "ideal",
    ("motion", "depth_range"): [0.001, math.inf]}
REQUIREMENT_KEYS = ("min_tension", "disturbance_scale", "reaching_rate", "area")


def key_paths() -> list[tuple[str, Path_]]:
    return [(seed, path) for seed, doc in SEEDS.items() for path in nodes(doc)
            if isinstance(path[-1], str)]


@settings(max_examples=20, **SETTINGS)
@given(case=st.sampled_from(key_paths()),
       command=st.sampled_from(("check", "contains", "region", "margin")))
def test_deleted_keys(capsys, dirs, case, command):
    seed, path = case
    doc = SEEDS[seed]
    ce, rq = doc.get("certify", {}), doc.get("requirements", {})
    result = run_command(capsys, command, deleted(doc, path), dirs)
    code = result[0]
    if path in REQUIRED:
        assert_refused(result, "missing", re.escape(f"'{field_name(path)}'"))
    elif path in DEFAULTS and DEFAULTS[path] == get(doc, path):
        # Nothing lost: a key deleted to its documented default changes nothing.
        assert code == seed_exit(seed, command), f"{seed}: deleting {field_name(path)}"
    elif path == ("certify", "switching") and ce[path[-1]] != "ideal":
        assert_refused(result, r"certify\.(layer_width|sample_time)")
    elif path in (("certify", "layer_width"), ("certify", "sample_time")):
        assert_refused(result, re.escape(field_name(path)), "missing")
    elif path[0] == "requirements" and path[-1] in REQUIREMENT_KEYS and command == "check":
        # One requirement fewer: what held still holds.
        assert code == 0 or seed_exit(seed, command) != 0, field_name(path)
    elif path == ("requirements", "region"):
        if any(k in rq for k in REQUIREMENT_KEYS[:3]) or command in ("contains", "margin"):
            assert_refused(result, r"requirements\.region")
    elif path[:2] == ("requirements", "region"):
        assert_refused(result, r"requirements\.region")


# --------------------------------------------------------------------------- unknown keys

UNKNOWN_NAMES = ("unknown", "Mass", "masss", "lamda", "Force", "kind_", "regions", "box2",
                 "min-tension", "ünïcödé", "", "a.b", "inertia ", "Method")


def table_paths() -> list[tuple[str, Path_]]:
    out = []
    for seed, doc in SEEDS.items():
        out.append((seed, ()))
        out += [(seed, p) for p in nodes(doc) if isinstance(get(doc, p), dict)]
    return out


@settings(max_examples=50, **SETTINGS)
@given(case=st.sampled_from(table_paths()), key=st.sampled_from(UNKNOWN_NAMES),
       value=st.sampled_from([1, 0.5, "x", True, [1.0], {"a": 1}]),
       command=st.sampled_from(("check", "contains", "region", "box")))
def test_unknown_keys_are_errors(capsys, dirs, case, key, value, command):
    seed, path = case
    doc = copy.deepcopy(SEEDS[seed])
    if command == "box" and motion_kind(doc) == "xyz":
        command = "region"
    table = get(doc, path)
    table[key] = value
    result = run_command(capsys, command, doc, dirs)
    name = f"{field_name(path)}.{key}" if path else key
    assert_refused(result, "unknown key", re.escape(repr(name)))


# --------------------------------------------------------------------------- structure

KIND_REGIONS = {"x": {"box": [[-0.05, 0.05]]}, "y": {"box": [[-0.05, 0.05]]},
                "z": {"box": [[1.0, 1.5]]}, "xy": {"box": [[0.0, 0.05], [0.0, 0.05]]},
                "xyz": {"box": [[0.0, 0.05], [0.0, 0.05], [1.0, 1.2]]}}
SWITCHINGS = (None, "ideal", "boundary_layer", "sampled", "chattering", "Ideal")
WIDTHS = (None, 0.01, 1e-9, 0.5, 1e6, 0.0, 1e-12)
PERIODS = (None, 1e-3, 1e-6, 0.05, 1.0, 1e3, 1e4)
TENSIONS = (None, 0.0, 1.0, 30.0, 1e3, 1e7, 1e8, -1.0)


@st.composite
def structural(draw):
    seed = draw(st.sampled_from(SEED_NAMES))
    doc = copy.deepcopy(SEEDS[seed])
    if draw(st.booleans()):
        kind = draw(st.sampled_from(("x", "y", "z", "xy", "xyz", "XY", "xz", "")))
        doc["motion"]["kind"] = kind
        if kind in KIND_REGIONS and draw(st.booleans()):
            doc["requirements"]["region"] = copy.deepcopy(KIND_REGIONS[kind])
    if draw(st.booleans()):
        depth = draw(st.sampled_from((None, [0.5, 2.0], [0.001, math.inf], [0.9, 1.1],
                                      [1.0, 1.0], [2.0, 0.5], [1.5, 2.0], [0.5, 1e3])))
        doc["motion"].pop("depth_range", None)
        if depth is not None:
            doc["motion"]["depth_range"] = depth
    ce = doc.setdefault("certify", {})
    if draw(st.booleans()):
        method = draw(st.sampled_from((None, "paper", "tight", "phase", "Phase", "exact")))
        ce.pop("method", None)
        if method is not None:
            ce["method"] = method
    if draw(st.booleans()):
        for key in ("switching", "layer_width", "sample_time"):
            ce.pop(key, None)
        for key, value in (("switching", draw(st.sampled_from(SWITCHINGS))),
                           ("layer_width", draw(st.sampled_from(WIDTHS))),
                           ("sample_time", draw(st.sampled_from(PERIODS)))):
            if value is not None:
                ce[key] = value
    if draw(st.booleans()):
        for key in ("min_tension", "max_tension"):
            ce.pop(key, None)
            value = draw(st.sampled_from(TENSIONS))
            if value is not None:
                ce[key] = value
    command = draw(st.sampled_from(commands_for(doc)))
    method = draw(st.sampled_from((None, None, "paper", "tight", "phase")))
    return seed, doc, command, method


def expected_refusal(doc: dict[str, Any], method: str | None) -> str | None:
    """A reason the file must be refused (exit 2), from docs/problem-file.md, or None."""
    mo, ce, rq = doc["motion"], doc.get("certify", {}), doc.get("requirements", {})
    kind = mo["kind"]
    if kind not in DIMENSION:
        return "motion.kind"
    if "depth_range" in mo:
        if "z" not in kind:
            return "motion.depth_range"
        lo, hi = mo["depth_range"]
        if not lo <= mo["start"][2] <= hi:
            return "motion.depth_range"
    if ce.get("method", "phase") not in ("paper", "tight", "phase"):
        return "certify.method"
    switching = ce.get("switching", "ideal")
    if switching not in ("ideal", "boundary_layer", "sampled"):
        return "certify.switching"
    if ("layer_width" in ce) != (switching == "boundary_layer"):
        return "layer_width"
    if ("sample_time" in ce) != (switching == "sampled"):
        return "sample_time"
    if "layer_width" in ce and not 1e-9 <= ce["layer_width"] <= 1e6:
        return "certify.layer_width"
    if "sample_time" in ce and not 1e-6 <= ce["sample_time"] <= 1e3:
        return "certify.sample_time"
    t_min = ce.get("min_tension", 0.0)
    if not 0 <= t_min <= 1e7:
        return "certify.min_tension"
    if "max_tension" in ce and not (0 < ce["max_tension"] <= 1e7 and ce["max_tension"] > t_min):
        return "certify.max_tension"
    region = rq.get("region")
    if region is not None:
        if "box" in region and len(region["box"]) != DIMENSION[kind]:
            return "requirements.region"
        if "polygon" in region and (DIMENSION[kind] == 1
                                    or ("depth" in region) != (DIMENSION[kind] == 3)):
            return "requirements.region"
    if "area" in rq and DIMENSION[kind] == 3:
        return "requirements.area"
    if (method or ce.get("method", "phase")) == "paper" and switching != "ideal":
        return "paper"
    return None


def without_switching_and_limits(doc: dict[str, Any]) -> dict[str, Any]:
    new = copy.deepcopy(doc)
    for key in ("switching", "layer_width", "sample_time", "min_tension", "max_tension"):
        new.get("certify", {}).pop(key, None)
    return new


@settings(max_examples=20, **SETTINGS)
@given(case=structural())
def test_motion_method_switching_and_tension_limits(capsys, dirs, case):
    seed, doc, command, method = case
    extra = ("--method", method) if method else ()
    result = run_command(capsys, command, doc, dirs, extra=extra)
    reason = expected_refusal(doc, method)
    if reason is not None:
        assert_refused(result)
    relaxed = without_switching_and_limits(doc)
    if result[0] == 0 and command in ("check", "contains") and relaxed != doc:
        # Bounds that cover a boundary layer or sampled switching, and tension limits,
        # only shrink the certified set: certified with them, certified without.
        assert certified(capsys, command, relaxed, dirs, extra) == 0, \
            f"{seed}: certified with {doc['certify']}, not under ideal switching without limits"


# --------------------------------------------------------------------------- task regions

COORDS = (0.0, -0.0, 0.05, -0.05, 0.01, 0.2, 1.0, 5e-324, -5e-324, 1e-300, 1e3, -1e3, 1e155,
          -1e155, 1e300, -1e300, 1.7976931348623157e308, -1.7976931348623157e308)
DEPTHS = (1.0, 1.2, 1.5, 0.5, 2.0, 3.0, 1e-3, 1e3, 1e300, -1.0, 0.0, 5e-324)
POLYGONS = {
    "square": [[0.0, 0.0], [0.05, 0.0], [0.05, 0.05], [0.0, 0.05]],
    "bow-tie": [[0.0, 0.0], [0.05, 0.05], [0.05, 0.0], [0.0, 0.05]],
    "bow-tie-asym": [[0.0, 0.0], [0.05, 0.03], [0.05, 0.0], [0.0, 0.05]],
    "collinear": [[0.0, 0.0], [0.01, 0.01], [0.02, 0.02]],
    "collinear-4": [[0.0, 0.0], [0.01, 0.0], [0.03, 0.0], [0.02, 0.0]],
    "one-point": [[0.01, 0.01], [0.01, 0.01], [0.01, 0.01]],
    "closed": [[0.0, 0.0], [0.05, 0.0], [0.0, 0.05], [0.0, 0.0]],
    "spike": [[0.0, 0.0], [0.05, 0.0], [0.05, 0.05], [0.05, 0.0], [0.0, 0.05]],
    "huge": [[0.0, 0.0], [1e300, 0.0], [0.0, 1e300]],
    "max": [[-1.7976931348623157e308, -1.7976931348623157e308],
            [1.7976931348623157e308, -1.7976931348623157e308], [0.0, 1.7976931348623157e308]],
    "tiny": [[0.0, 0.0], [1e-300, 0.0], [0.0, 1e-300]],
    "small": [[0.0, 0.0], [1e-150, 0.0], [0.0, 1e-150]],
    "subnormal": [[0.0, 0.0], [5e-324, 0.0], [0.0, 5e-324]],
    "far": [[1e3, 1e3], [1e3 + 0.05, 1e3], [1e3, 1e3 + 0.05]],
    "sliver": [[0.0, 0.0], [0.05, 1e-17], [0.1, 0.0]],
    "two": [[0.0, 0.0], [0.05, 0.0]],
}
SELF_INTERSECTING = {"bow-tie", "bow-tie-asym", "spike"}
ZERO_AREA = {"collinear", "collinear-4", "one-point", "tiny", "subnormal"}


@st.composite
def regions(draw, axes: tuple[int, ...]):
    """(region table, whether it must be refused, whether it reaches 10 m sideways,
    its depth interval or None)."""
    dimension = len(axes)
    if dimension >= 2 and draw(st.booleans()):
        name = draw(st.sampled_from(sorted(POLYGONS)))
        verts = POLYGONS[name]
        table: dict[str, Any] = {"polygon": copy.deepcopy(verts)}
        refused = name in SELF_INTERSECTING | ZERO_AREA | {"two"}
        depth = None
        if dimension == 3:
            depth = [draw(st.sampled_from(DEPTHS)), draw(st.sampled_from(DEPTHS))]
            table["depth"] = depth
            refused = refused or not depth[0] < depth[1]
        far = any(abs(c) >= 10 for v in verts for c in v)
        return table, refused, far, depth
    pairs, refused, far, depth = [], False, False, None
    for axis in axes:
        pool = DEPTHS if axis == 2 else COORDS
        lo, hi = draw(st.sampled_from(pool)), draw(st.sampled_from(pool))
        pairs.append([lo, hi])
        refused = refused or not lo < hi
        far = far or (axis < 2 and max(abs(lo), abs(hi)) >= 10)
        depth = [lo, hi] if axis == 2 else depth
    return {"box": pairs}, refused, far, depth


def region_option(table: dict[str, Any]) -> str:
    if "box" in table:
        return "box:" + ",".join(repr(c) for pair in table["box"] for c in pair)
    text = "polygon:" + ";".join(f"{x!r},{y!r}" for x, y in table["polygon"])
    if "depth" in table:
        text += ":" + ",".join(repr(z) for z in table["depth"])
    return text


@settings(max_examples=25, **SETTINGS)
@given(data=st.data())
def test_task_regions(capsys, dirs, data):
    seed = data.draw(st.sampled_from(SEED_NAMES))
    doc = copy.deepcopy(SEEDS[seed])
    kind = motion_kind(doc)
    table, refused, far, depth = data.draw(regions(AXES[kind]))
    on_command_line = data.draw(st.booleans())
    cheap = ("check", "contains", "margin") if kind == "xyz" else (
        "check", "contains", "contains", "margin", "max-eta", "max-disturbance")
    command = data.draw(st.sampled_from(cheap))
    extra: tuple[str, ...] = ()
    if on_command_line and command != "check":
        extra = ("--region", region_option(table))
    else:
        doc["requirements"]["region"] = table
    code, out, err = run_command(capsys, command, doc, dirs, extra=extra)
    if refused:
        assert_refused((code, out, err), "region|box|polygon|depth")
    if far:
        # A set-point 10 m sideways of a base of half edge 0.47 m hangs outside the
        # cables' reach: no tension holds it there, nothing there is certified (no
        # reaching rate, no disturbance scale, no tension margin either).
        assert code != 0, f"{command} {extra} certified {table}:\n{out[:1500]}"
    span = doc["motion"].get("depth_range")
    if depth is not None and span is not None and not span[0] <= depth[0] < depth[1] <= span[1]:
        # Set-points are certified within the motion's depth range only.
        assert code != 0, f"{command} {extra} certified {table} beyond {span}:\n{out[:1500]}"


# --------------------------------------------------------------------------- free text

NON_FINITE_WORD = re.compile(r"(?i)(?<![\w.])[-+]?(nan|inf|infinity)(?![\w])")


@settings(max_examples=12, **SETTINGS)
@given(seed=st.sampled_from([s for s in SEED_NAMES if motion_kind(SEEDS[s]) != "xyz"]),
       key=st.sampled_from(("name", "source", "description")),
       value=st.one_of(st.text(max_size=40),
                       st.sampled_from(("", "<testsuite>&amp;</testsuite>", "]]>", "\x00",
                                        "\x1b[31m", "\ufeff", "\u202e", "x" * 5000,
                                        "\U0001f600", "\\", "\"\"\"", "\x7f"))
                       ).filter(lambda v: NON_FINITE_WORD.search(v) is None),
       command=st.sampled_from(("check", "contains", "region")))
def test_free_text_fields(capsys, dirs, seed, key, value, command):
    """Any TOML string is a name: it changes no answer and comes back as written."""
    doc = {**SEEDS[seed], key: value}
    code, out, _ = run_command(capsys, command, doc, dirs)
    assert code == seed_exit(seed, command), (key, value)
    if command != "check" and key == "name":
        assert strict_json(out)["problem"] == value


# --------------------------------------------------------------------------- --point

POINT_COORDS = ("0", "-0.0", "0.1", "-0.1", "1", "1e3", "-1e3", "5e-324", "1e-300", "1e155",
                "-1e155", "1e300", "1.7976931348623157e308", "-1.7976931348623157e308",
                "nan", "inf", "-inf", "1e309")


@settings(max_examples=30, **SETTINGS)
@given(seed=st.sampled_from([s for s in SEED_NAMES if motion_kind(SEEDS[s]) != "xyz"]),
       coords=st.lists(st.sampled_from(POINT_COORDS), min_size=1, max_size=3))
def test_project_extreme_points(capsys, dirs, seed, coords):
    doc = SEEDS[seed]
    dim = DIMENSION[motion_kind(doc)]
    coords = (coords * 3)[:dim]
    folder = dirs.new()
    path = write(folder, doc)
    argv = ("query", "project", str(path), "--point", ",".join(coords), "--json")
    code, out, err = run(capsys, *argv)
    assert_well_behaved(code, out, err, argv)
    if not all(math.isfinite(float(c)) for c in coords):
        assert_refused((code, out, err), "--point", "finite")
        return
    answer = strict_json(out)
    if answer["status"] == "certified":
        assert answer["distance"] is not None and answer["distance"] >= 0, answer
        assert_answer_sound(path, "project", answer, ())
    assert code == {"certified": 0, "inconclusive": 3}.get(answer["status"], 1), answer


# --------------------------------------------------------------------------- bytes

INTERESTING_BYTES = (b"\x00", b"\xff", b"\xfe", b"\xef\xbb\xbf", b"\r", b"\n", b"\n[robot]\n",
                     b"=", b'"', b"[[", b"\xc3\x28", b"\xed\xa0\x80", b"\xc0\xaf",
                     b"\xf8\x88\x80\x80\x80", b"\xe2\x82", b"#", b"\t", b"\\", b"'''")


@st.composite
def corruptions(draw):
    name = draw(st.sampled_from(sorted(SHIPPED_DOCS)))
    raw = (PROBLEMS / f"acc2004-table1-{name}.toml").read_bytes()
    how = draw(st.sampled_from(("truncate", "insert", "replace", "delete", "bom", "bom2",
                                "crlf", "utf16", "latin1", "nul-tail", "empty")))
    p = draw(st.integers(0, len(raw) - 1))
    chunk = draw(st.one_of(st.sampled_from(INTERESTING_BYTES), st.binary(min_size=1,
                                                                         max_size=6)))
    if how == "truncate":
        new = raw[:p]
    elif how == "insert":
        new = raw[:p] + chunk + raw[p:]
    elif how == "replace":
        new = raw[:p] + chunk[:1] + raw[p + 1:]
    elif how == "delete":
        new = raw[:p] + raw[p + draw(st.integers(1, 40)):]
    elif how == "bom":
        new = b"\xef\xbb\xbf" + raw
    elif how == "bom2":
        new = b"\xef\xbb\xbf\xef\xbb\xbf" + raw
    elif how == "crlf":
        new = raw.replace(b"\n", b"\r\n")
    elif how == "utf16":
        new = raw.decode("utf-8").encode("utf-16")
    elif how == "latin1":
        new = raw.replace(b"# ", "# é ".encode("latin-1"), 1)
    elif how == "nul-tail":
        new = raw + b"\x00" * draw(st.integers(1, 4))
    else:
        new = b""
    return name, how, new


@settings(max_examples=30, **SETTINGS)
@given(case=corruptions(), command=st.sampled_from(("check", "contains", "region", "margin")))
def test_corrupted_bytes(capsys, dirs, case, command):
    name, how, raw = case
    code, out, err = run_command(capsys, command, raw, dirs)
    try:
        raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        assert_refused((code, out, err), "UTF-8")
    if how in ("bom", "crlf"):
        # Not content: the shipped answer.
        assert code == seed_exit(name, command), (how, err)
    if how in ("bom2", "utf16", "latin1", "nul-tail"):
        assert_refused((code, out, err))
