"""Tests of the command line, ``certify.cli``: every query kind with --json, the
check table, and the exit codes 0 (certified), 1 (not certified), 2 (bad input),
3 (inconclusive).

The numbers the JSON reports are compared with values computed here from the
seed paper's Eqs. 36-41 (Table I, start at the origin, where the four pieces are
mirror images of the first-quadrant one), scipy, shapely and the closed-form
tensions, not with the package's Python API.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from factories import BASE_HALF_EDGE, ETA, GRAVITY, LAMBDA, MASS, START_DEPTH, table1_robot
from paper_equations import printed_quadrant
from paper_equations import printed_rows as paper_rows
from scipy.optimize import linprog, minimize
from shapely.geometry import Polygon as ShapelyPolygon

from certify.cli import main
from certify.robot import tensions_closed_form

ROOT = Path(__file__).resolve().parents[2]
F0 = str(ROOT / "problems" / "acc2004-table1-xy-F0.toml")
F3 = str(ROOT / "problems" / "acc2004-table1-xy-F3.toml")
S3 = np.sqrt(3.0)
M, A_HALF, G, Z, LAM, ETA = MASS, BASE_HALF_EDGE, GRAVITY, START_DEPTH, LAMBDA, ETA
TABLE1 = table1_robot()

COMMON = {"status", "method", "problem"}
REQUIRED = {
    "region": {"area", "pieces"},
    "chebyshev": {"center", "radius"},
    "box": {"lower", "upper", "area"},
    "max-eta": {"eta"},
    "max-disturbance": {"scale", "force"},
    "margin": {"min_tension", "cable"},
    "project": {"point", "distance"},
    "contains": {"certified"},
}


# --------------------------------------------------------------------------- independent values


def printed_rows(eta=ETA, Fx=3.0, Fy=3.0, m=M, a=A_HALF, g=G, z=Z, lam=LAM):
    """Eqs. 36-41 with x0 = y0 = 0, plus x_d, y_d >= 0, as A p <= b."""
    return paper_rows(m, a, g, z, lam, eta, Fx, Fy, 0.0, 0.0)


def quadrant_one(F: float) -> ShapelyPolygon:
    return printed_quadrant(M, A_HALF, G, Z, LAM, ETA, F, F)


def union_of(F: float):
    """Start at the origin: the hexagon's normals are symmetric in x and in y, and so
    are the paper's state ranges, so the pieces are mirror images of quadrant one."""
    q1 = quadrant_one(F)
    return shapely.union_all([shapely.affinity.scale(q1, sx, sy, origin=(0, 0))
                              for sx in (1, -1) for sy in (1, -1)])


def printed_max(which: str, corners: np.ndarray, F: float = 3.0) -> float:
    def rows(v):
        return printed_rows(eta=v, Fx=F, Fy=F) if which == "eta" else printed_rows(Fx=v, Fy=v)

    A0, b0 = rows(0.0)
    _, b1 = rows(1.0)
    slope = b1 - b0
    A_ub = np.concatenate([-slope] * len(corners))[:, None]
    b_ub = np.concatenate([b0 - A0 @ c for c in corners])
    res = linprog([-1.0], A_ub=A_ub, b_ub=b_ub, bounds=[(0, None)], method="highs")
    assert res.status == 0
    return float(res.x[0])


def paper_sampled_min_tension(box, F: float, n: int = 5) -> float:
    """min of the closed-form tensions over a grid of first-quadrant set-points of
    ``box`` and the paper's state box (x in [0, xd], xdd, d over their ranges)."""
    (x0, x1), (y0, y1) = box
    out = np.inf
    f = F / M
    for xd in np.linspace(x0, x1, 3):
        for yd in np.linspace(y0, y1, 3):
            axes = [np.linspace(0, xd, n), np.linspace(0, yd, n)]
            for D in (xd, yd):
                acc = np.linspace(-LAM**2 * D, 2 * f + ETA, n)
                axes.append((acc[:, None] - np.linspace(-F, F, 3)[None] / M).ravel())
            S = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 4)
            pos = np.column_stack([S[:, :2], np.full(len(S), Z)])
            out = min(out, float(tensions_closed_form(TABLE1, pos, S[:, 2:], G).min()))
    return out


# --------------------------------------------------------------------------- running the CLI


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def query_json(capsys, *argv: str) -> tuple[int, dict]:
    code, out, err = run(capsys, "query", *argv, "--json")
    assert err == ""
    return code, json.loads(out)


def assert_usage_error(code: int, out: str, err: str) -> None:
    assert code == 2
    assert out == ""
    assert "Traceback" not in err
    errors = [line for line in err.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1, err
    assert err.rstrip("\n").splitlines()[-1] == errors[0]


# --------------------------------------------------------------------------- every kind, --json


def test_region_json(capsys):
    code, d = query_json(capsys, "region", F3)
    assert code == 0
    assert COMMON | REQUIRED["region"] <= set(d)
    assert d["status"] == "certified" and d["method"] == "paper"
    assert d["problem"] == "ACC 2004 Table I, x-y motion, Fx = Fy = 3 N"
    union = union_of(3.0)
    assert d["area"] == pytest.approx(union.area, rel=1e-9)
    assert d["area"] == pytest.approx(4 * quadrant_one(3.0).area, rel=1e-9)
    quadrants = set()
    for piece in d["pieces"]:
        assert {"quadrant", "A", "b", "vertices"} <= set(piece)
        sx, sy = piece["quadrant"]
        assert {abs(sx), abs(sy)} == {1}
        quadrants.add((sx, sy))
        expected = shapely.affinity.scale(quadrant_one(3.0), sx, sy, origin=(0, 0))
        got = ShapelyPolygon(piece["vertices"])
        assert got.symmetric_difference(expected).area <= 1e-12
        A, b = np.array(piece["A"]), np.array(piece["b"])
        assert np.all(np.array(piece["vertices"]) @ A.T <= b + 1e-9)
    assert quadrants == {(1, 1), (-1, 1), (-1, -1), (1, -1)}


def test_region_text(capsys):
    code, out, err = run(capsys, "query", "region", F3)
    assert code == 0 and err == ""
    area = union_of(3.0).area
    assert f"{area:.6g}" in out
    assert out.count("quadrant") == 4


def test_method_option_changes_the_answer(capsys):
    _, paper = query_json(capsys, "region", F3)
    code, tight = query_json(capsys, "region", F3, "--method", "tight")
    assert code == 0 and tight["method"] == "tight"
    # tight = the paper's inequalities with eta - 2F/m (its e bound is F/m + eta, not 3F/m)
    A, b = printed_rows(eta=ETA - 2 * 3.0 / M)
    q1 = next(p for p in tight["pieces"] if p["quadrant"] == [1, 1])
    shape = shapely.box(-2, -2, 2, 2)
    for a_, b_ in zip(A, b, strict=True):
        u, off = a_ / np.linalg.norm(a_), b_ / np.linalg.norm(a_)
        if off > 4:
            continue
        t = np.array([-u[1], u[0]])
        shape = shape.intersection(ShapelyPolygon(
            [u * off + 50 * t, u * off + 50 * t - 50 * u, u * off - 50 * t - 50 * u,
             u * off - 50 * t]))
    assert ShapelyPolygon(q1["vertices"]).symmetric_difference(shape).area <= 1e-12
    assert tight["area"] > paper["area"]


def test_chebyshev_json(capsys):
    code, d = query_json(capsys, "chebyshev", F3)
    assert code == 0 and COMMON | REQUIRED["chebyshev"] <= set(d)
    union = union_of(3.0)
    hull = shapely.geometry.polygon.orient(union.convex_hull, sign=1.0)
    V = np.asarray(hull.exterior.coords)[:-1]
    E = np.roll(V, -1, axis=0) - V
    A = np.column_stack([E[:, 1], -E[:, 0]])
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    b = np.einsum("ij,ij->i", A, V)
    res = linprog([0, 0, -1], A_ub=np.column_stack([A, np.ones(len(A))]), b_ub=b,
                  bounds=[(None, None)] * 2 + [(0, None)], method="highs")
    assert d["radius"] == pytest.approx(res.x[2], abs=1e-7)
    centre = shapely.Point(*d["center"])
    assert union.buffer(1e-9).covers(centre.buffer(d["radius"] * (1 - 1e-9)))


def test_box_json(capsys):
    code, d = query_json(capsys, "box", F3)
    assert code == 0 and COMMON | REQUIRED["box"] <= set(d)
    union = union_of(3.0)
    lo, hi = np.array(d["lower"]), np.array(d["upper"])
    assert d["area"] == pytest.approx(np.prod(hi - lo), rel=1e-12)
    assert union.buffer(1e-9).covers(shapely.box(*lo, *hi))
    # The union is convex: the best box is a smooth convex program on its hull.
    hull = shapely.geometry.polygon.orient(union.convex_hull, sign=1.0)
    V = np.asarray(hull.exterior.coords)[:-1]
    E = np.roll(V, -1, axis=0) - V
    A = np.column_stack([E[:, 1], -E[:, 0]])
    b = np.einsum("ij,ij->i", A, V)

    def corners(v):
        return np.array([[v[0], v[1]], [v[0], v[3]], [v[2], v[1]], [v[2], v[3]]])

    res = minimize(lambda v: -np.log(v[2] - v[0]) - np.log(v[3] - v[1]), [-0.05, -0.05, 0.05, 0.05],
                   method="SLSQP", options={"ftol": 1e-14, "maxiter": 500},
                   constraints=[{"type": "ineq", "fun": lambda v: (b - corners(v) @ A.T).ravel()}])
    assert d["area"] == pytest.approx((res.x[2] - res.x[0]) * (res.x[3] - res.x[1]), rel=1e-6)


def test_max_eta_json(capsys):
    code, d = query_json(capsys, "max-eta", F3)     # the file's region [0, 0.05]^2
    assert code == 0 and COMMON | REQUIRED["max-eta"] <= set(d)
    corners = np.array([[0, 0], [0, 0.05], [0.05, 0], [0.05, 0.05]])
    assert d["eta"] == pytest.approx(printed_max("eta", corners), rel=1e-7)
    code, d = query_json(capsys, "max-eta", F3, "--region", "box:0,0.1,0,0.02")
    corners = np.array([[0, 0], [0, 0.02], [0.1, 0], [0.1, 0.02]])
    assert code == 0
    assert d["eta"] == pytest.approx(printed_max("eta", corners), rel=1e-7)


def test_max_disturbance_json(capsys):
    code, d = query_json(capsys, "max-disturbance", F3)
    assert code == 0 and COMMON | REQUIRED["max-disturbance"] <= set(d)
    corners = np.array([[0, 0], [0, 0.05], [0.05, 0], [0.05, 0.05]])
    s = printed_max("scale", corners)
    assert d["scale"] == pytest.approx(s, rel=1e-7)
    np.testing.assert_allclose(d["force"], [d["scale"], d["scale"], 0.0], rtol=1e-12)
    # F0 has no disturbance: the direction is ones on x and y, the same answer.
    code, d0 = query_json(capsys, "max-disturbance", F0)
    assert code == 0 and d0["scale"] == pytest.approx(s, rel=1e-7)


def test_margin_json(capsys):
    code, d = query_json(capsys, "margin", F3)
    assert code == 0 and COMMON | REQUIRED["margin"] <= set(d)
    sampled = paper_sampled_min_tension(((0, 0.05), (0, 0.05)), 3.0)
    assert d["min_tension"] <= sampled + 1e-9
    assert d["min_tension"] >= 0.9 * sampled
    assert d["cable"] in range(1, 7)


def test_project_json(capsys):
    union = union_of(3.0)
    for point in ("1,1", "-0.5,0.02", "0.01,0.01", "0.1,-0.3"):
        code, d = query_json(capsys, "project", F3, f"--point={point}")
        assert code == 0 and COMMON | REQUIRED["project"] <= set(d)
        p = shapely.Point(*map(float, point.split(",")))
        assert d["distance"] == pytest.approx(union.distance(p), abs=1e-7)
        assert union.buffer(1e-8).covers(shapely.Point(*d["point"]))


def test_project_point_with_negative_x_as_separate_argument(capsys):
    code, d = query_json(capsys, "project", F3, "--point", "-0.5,0.02")
    assert code == 0
    assert d["distance"] == pytest.approx(union_of(3.0).distance(shapely.Point(-0.5, 0.02)),
                                          abs=1e-7)


def test_contains_json_box_and_polygon(capsys):
    union = union_of(3.0)
    code, d = query_json(capsys, "contains", F3)
    assert code == 0 and COMMON | REQUIRED["contains"] <= set(d)
    assert d["certified"] is True
    # straddling the start, non-convex: inside
    poly = "polygon:-0.05,-0.05;0.05,-0.05;0.05,0.05;0,0;-0.05,0.05"
    assert union.covers(shapely.Polygon([(-0.05, -0.05), (0.05, -0.05), (0.05, 0.05), (0, 0),
                                         (-0.05, 0.05)]))
    code, d = query_json(capsys, "contains", F3, "--region", poly)
    assert code == 0 and d["certified"] is True
    # a big box: not certified, exit 1
    assert not union.covers(shapely.box(-1, -1, 1, 1))
    code, d = query_json(capsys, "contains", F3, "--region", "box:-1,1,-1,1")
    assert code == 1 and d["certified"] is False and d["status"] == "not_certified"


@pytest.mark.parametrize("kind", ["margin", "max-eta", "max-disturbance"])
def test_not_certified_answers_exit_1(capsys, kind):
    code, d = query_json(capsys, kind, F3, "--region", "box:-1,1,-1,1")
    assert code == 1
    assert d["status"] == "not_certified"


def test_an_empty_region_exits_1_with_no_numbers(capsys, write_toml):
    text = Path(F3).read_text().replace("eta = 0.1 ", "eta = 1000.0 ")
    path = write_toml(text)
    for kind in ("region", "chebyshev", "box"):
        code, d = query_json(capsys, kind, str(path))
        assert code == 1 and d["status"] == "empty"
        for key in REQUIRED[kind] - {"pieces", "area"}:
            assert d[key] is None
    code, d = query_json(capsys, "project", str(path), "--point", "0,0")
    assert code == 1 and d["status"] == "empty" and d["point"] is None


# --------------------------------------------------------------------------- exit 2: bad input


def test_missing_file(capsys, tmp_path):
    assert_usage_error(*run(capsys, "query", "region", str(tmp_path / "nope.toml")))


def test_bad_toml(capsys, write_toml):
    path = write_toml("name = \n[robot\n")
    code, out, err = run(capsys, "query", "region", str(path))
    assert_usage_error(code, out, err)
    assert "TOML" in err


@pytest.mark.parametrize("region", ["box:1,2,3", "circle:0,1", "box:a,b,c,d", "box:1,0,0,1",
                                    "polygon:0,0;1,1", "polygon:0,0;1,1;1,0;0,1", "box:0,nan,0,1"])
def test_bad_region(capsys, region):
    assert_usage_error(*run(capsys, "query", "contains", F3, f"--region={region}"))


@pytest.mark.parametrize("argv", [
    ["query", "volume", F3],
    ["query", "project", F3],
    ["query", "project", F3, "--point", "1"],
    ["query", "project", F3, "--point", "a,b"],
    ["query", "region", F3, "--method", "magic"],
    ["query"],
    [],
    ["frobnicate"],
])
def test_bad_arguments(capsys, argv):
    assert_usage_error(*run(capsys, *argv))


@pytest.mark.parametrize("kind", ["contains", "margin", "max-eta", "max-disturbance"])
def test_query_needing_a_region_without_one(capsys, write_toml, kind):
    text = Path(F3).read_text()
    text = text[: text.index("[requirements]")]
    path = write_toml(text)
    code, out, err = run(capsys, "query", kind, str(path))
    assert_usage_error(code, out, err)
    assert "region" in err


# --------------------------------------------------------------------------- exit 3: inconclusive


@pytest.mark.parametrize("argv", [["box"]])
def test_inaccurate_solver_is_inconclusive(capsys, inaccurate_solver, argv):
    code, out, _ = run(capsys, "query", argv[0], F3, *argv[1:], "--json")
    assert code == 3
    d = json.loads(out)
    assert d["status"] == "inconclusive"
    for key in REQUIRED[argv[0]]:
        assert d[key] is None
    code, out, _ = run(capsys, "query", argv[0], F3, *argv[1:])
    assert code == 3 and "inconclusive" in out


# --------------------------------------------------------------------------- certify check


def table_rows(out: str) -> list[list[str]]:
    lines = out.strip().splitlines()
    header = lines[0].split()
    assert header[:7] == ["problem", "method", "requirement", "required", "certified", "margin",
                          "result"]
    assert set(lines[1]) <= {"-", " "}
    return [line.split() for line in lines[2:]]


def test_check_shipped_problems(capsys):
    code, out, err = run(capsys, "check", F0, F3)
    assert code == 0 and err == ""
    rows = table_rows(out)
    by = {(Path(r[0]).name, r[2]): r for r in rows}
    for name in ("acc2004-table1-xy-F0.toml", "acc2004-table1-xy-F3.toml"):
        for req in ("region", "min_tension", "disturbance_scale"):
            assert by[(name, req)][-1] == "pass"
    corners = np.array([[0, 0], [0, 0.05], [0.05, 0], [0.05, 0.05]])
    s = printed_max("scale", corners)
    row = by[("acc2004-table1-xy-F3.toml", "disturbance_scale")]
    assert float(row[3]) == 3.0
    assert float(row[4]) == pytest.approx(s, rel=1e-5)
    assert float(row[5]) == pytest.approx(s - 3.0, rel=1e-5)
    row = by[("acc2004-table1-xy-F3.toml", "min_tension")]
    sampled = paper_sampled_min_tension(((0, 0.05), (0, 0.05)), 3.0)
    assert 0.9 * sampled <= float(row[4]) <= sampled + 1e-5
    row = by[("acc2004-table1-xy-F3.toml", "region")]
    assert row[3:5] == ["certified", "certified"]
    # the region margin is how far [0, 0.05]^2 clears the certified boundary
    clearance = union_of(3.0).exterior.distance(shapely.Point(0.05, 0.05))
    assert float(row[5]) == pytest.approx(clearance, rel=1e-5)


def _with_requirements(extra: str) -> str:
    text = Path(F3).read_text()
    return text[: text.index("[requirements]")] + "[requirements]\n" + extra


@pytest.mark.parametrize("requirements", [
    'region = { box = [[0.0, 0.5], [0.0, 0.5]] }\n',
    'region = { box = [[0.0, 0.05], [0.0, 0.05]] }\nmin_tension = 1000.0\n',
    'region = { box = [[0.0, 0.05], [0.0, 0.05]] }\ndisturbance_scale = 10.0\n',
    'area = 1.0\n',
])
def test_check_failing_requirement_exits_1(capsys, write_toml, requirements):
    path = write_toml(_with_requirements(requirements))
    code, out, err = run(capsys, "check", str(path))
    assert code == 1 and err == ""
    rows = table_rows(out)
    assert any(r[-1] == "FAIL" for r in rows)


def test_check_inconclusive_exits_3(capsys, monkeypatch):
    import certify.check as check_module
    from certify.queries.robustness import MaxDisturbanceAnswer
    from certify.vocabulary import Status

    def inconclusive(region, task):
        return MaxDisturbanceAnswer(status=Status.INCONCLUSIVE, region=region, how="test",
                                    task=task, scale=None, direction=(1.0, 1.0, 0.0))

    monkeypatch.setattr(check_module, "max_disturbance", inconclusive)
    code, out, _ = run(capsys, "check", F3)
    assert code == 3
    rows = table_rows(out)
    assert next(r for r in rows if r[2] == "disturbance_scale")[-1] == "INCONCLUSIVE"


@pytest.mark.parametrize("bad", ["missing", "toml", "value"])
def test_check_with_a_bad_file_exits_2_and_prints_nothing(capsys, write_toml, tmp_path, bad):
    if bad == "missing":
        path = tmp_path / "missing.toml"
    elif bad == "toml":
        path = write_toml("this is not toml", name="bad.toml")
    else:
        path = write_toml(Path(F3).read_text().replace("mass = 11.68", "mass = -1"),
                          name="bad.toml")
    assert_usage_error(*run(capsys, "check", F0, str(path), F3))


# --------------------------------------------------------------------------- real processes


def test_python_m_certify_query():
    proc = subprocess.run([sys.executable, "-m", "certify", "query", "region", F3, "--json"],
                          capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    d = json.loads(proc.stdout)
    assert d["area"] == pytest.approx(union_of(3.0).area, rel=1e-9)


def test_python_m_certify_bad_input():
    proc = subprocess.run([sys.executable, "-m", "certify", "query", "contains", F3,
                           "--region", "box:0,1"], capture_output=True, text=True, timeout=120,
                          cwd=ROOT)
    assert_usage_error(proc.returncode, proc.stdout, proc.stderr)


# --------------------------------------------------------------------------- start-up


def modules_loaded_by(code: str) -> set[str]:
    """The top-level packages a fresh interpreter has imported after ``code``."""
    out = subprocess.run([sys.executable, "-c", code + "\nimport sys\n"
                          "print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))"],
                         capture_output=True, text=True, check=True, cwd=ROOT)
    return set(out.stdout.split())


def test_the_parser_loads_nothing_heavy():
    """--help and usage errors answer before numpy, a solver or a plotting library load."""
    loaded = modules_loaded_by("from certify.cli import build_parser\nbuild_parser()")
    assert not loaded & {"numpy", "scipy", "cvxpy", "clarabel", "matplotlib", "shapely",
                         "jinja2", "pandas"}


def test_a_region_query_loads_no_solver_and_no_plotting():
    loaded = modules_loaded_by(
        "import contextlib, io\nfrom certify.cli import main\n"
        f"with contextlib.redirect_stdout(io.StringIO()): main(['query', 'region', {F3!r}])")
    assert "numpy" in loaded
    assert not loaded & {"scipy", "cvxpy", "clarabel", "matplotlib", "jinja2", "pandas"}
