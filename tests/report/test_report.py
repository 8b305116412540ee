"""Tests of ``certify report``: the files it writes, their values, determinism,
atomicity, escaping, errors, and the committed reports under ``reports/``.

Values in the written files are compared with values recomputed here through
the region and query API, from the problem file by hand (shoelace areas of the
listed vertices, shapely areas of the listed slice polygons, the single-axis
form of the paper's conditions, Eq. 33's g − 3F_z/m), by simulation, and from
the README's printed example; the HTML and Markdown are parsed, never
string-compared with the code's own output.

The values are checked in the committed report of every shipped problem
(``problems/*.toml``: x-y, one-axis x, y, z and x-y-z motion, the seed's robot
and robots with their own layout); that the committed reports are what the code
writes today is checked by regenerating one problem of each kind (the ``fresh``
fixture, two processes at a time), and every one of them under ``-m slow``.
"""

from __future__ import annotations

import base64
import io
import json
import os
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from types import SimpleNamespace
from typing import Any
from xml.etree import ElementTree

import numpy as np
import pytest
import shapely
from factories import out_of_range

from certify.check import check_problem
from certify.cli import main
from certify.errors import ProblemError
from certify.overrides import with_overrides
from certify.problem import METHODS, load_problem
from certify.queries import chebyshev, contains, largest_box, margin, max_disturbance, max_eta
from certify.report import facts as facts_module
from certify.report.axis import axis_window
from certify.report.facts import NOT_SIMULATED
from certify.report.progress import StatusLine
from certify.report.provenance import provenance, report_date, versions
from certify.report.validation import (
    line_sample_points,
    sample_points,
    unavailable,
    validate,
)
from certify.report.writer import write_reports
from certify.shapes import Box
from certify.simulate import SimulationSettings
from certify.workspace import certified_set
from certify.workspace import certified_set as certified_region

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = tuple(sorted(f"problems/{p.name}" for p in (ROOT / "problems").glob("*.toml")))
XY_F0 = "problems/acc2004-table1-xy-F0.toml"
XY_F3 = "problems/acc2004-table1-xy-F3.toml"
PLANE = (XY_F0, XY_F3)
LINE = tuple(p for p in SHIPPED if re.search(r"-[xyz]-F\d\.toml$", p))
HORIZONTAL = tuple(p for p in LINE if "-z-" not in p)
VERTICAL = tuple(p for p in LINE if "-z-" in p)
VOLUME = ("problems/acc2004-table1-xyz-F0.toml",)
#: The figures of a report, by the motion's dimension.
FIGURES_OF = {1: ("region", "robot", "disturbance", "validation"),
              2: ("region", "robot", "methods", "disturbance", "validation"),
              3: ("region", "robot", "slices", "methods", "disturbance", "validation")}
FIGURES = FIGURES_OF[2]
EPOCH = "1700000000"          # 2023-11-14T22:13:20Z
EPOCH_DATE = "2023-11-14T22:13:20Z"
#: The paper's cable normals n_i (rows), typed in from the statics, independent of
#: certify.robot: the hexagon n_i·p + a ≥ 0.
NORMALS = np.array([[3 ** 0.5, -1.0], [0.0, -2.0], [0.0, 2.0], [3 ** 0.5, 1.0],
                    [-(3 ** 0.5), -1.0], [-(3 ** 0.5), 1.0]])


def figures_of(problem: str, validated: bool = True) -> tuple[str, ...]:
    """The figures of ``problem``'s report, written with ``--validate`` or not."""
    names = FIGURES_OF[load_problem(ROOT / problem).motion.dimension]
    return names if validated else tuple(n for n in names if n != "validation")


def files_of(problem: str, validated: bool = True) -> set[str]:
    return {"index.md", "index.html", "certificate.json",
            *(f"{n}.svg" for n in figures_of(problem, validated))}


#: The files of a report written without ``--validate``.
FILES = files_of(XY_F0, validated=False)


def shoelace(v: np.ndarray) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


#: The problems every default run reports afresh (a planar and a one-axis set); the
#: others only under ``-m slow``.
FRESH = (XY_F3, "problems/acc2004-table1-z-F3.toml")


def regenerate(out: Path, problems: tuple[str, ...]) -> Path:
    """``problems`` reported into ``out`` as documented (from the repository root, with
    ``--validate``, a fixed date), half of them by a second process at the same time (the output is
    per problem, so the two cannot collide)."""
    others, mine = problems[len(problems) // 2:], problems[:len(problems) // 2]
    env = {**os.environ, "SOURCE_DATE_EPOCH": EPOCH}
    side = subprocess.Popen([sys.executable, "-m", "certify", "report", *others, "-o",
                             str(out), "--validate", "--quiet"], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        with pytest.MonkeyPatch.context() as mp:
            mp.chdir(ROOT)
            mp.setenv("SOURCE_DATE_EPOCH", EPOCH)
            if mine:
                assert main(["report", *mine, "-o", str(out), "--validate", "--quiet"]) == 0
    finally:
        _, err = side.communicate(timeout=900)
    assert side.returncode == 0, err
    return out


@pytest.fixture(scope="module")
def fresh(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The :data:`FRESH` reports regenerated."""
    return regenerate(tmp_path_factory.mktemp("reports"), FRESH)


@pytest.fixture(scope="module")
def committed() -> Path:
    """The committed reports (``reports/``), whose content the tests check against the
    query API; that they are what the code writes today is checked by
    :func:`test_committed_reports_are_up_to_date` (every one of them under ``-m slow``)."""
    return ROOT / "reports"


def folder(base: Path, problem: str) -> Path:
    return base / Path(problem).stem


# --------------------------------------------------------------------------- HTML parsing


class Page(HTMLParser):
    """Collects the tables (rows of cell texts), images, headings and tags of a page."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[str] = []
        self.images: list[dict[str, str | None]] = []
        self.tables: list[list[list[str]]] = []
        self.headings: list[str] = []
        self.text: list[str] = []
        self._cell: list[str] | None = None
        self._heading: list[str] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append(tag)
        if tag == "img":
            self.images.append(dict(attrs))
        elif tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self.tables[-1].append([])
        elif tag in ("td", "th"):
            self._cell = []
        elif tag in ("h1", "h2", "h3"):
            self._heading = []

    def handle_endtag(self, tag: str) -> None:
        if tag in ("td", "th") and self._cell is not None:
            self.tables[-1][-1].append("".join(self._cell).strip())
            self._cell = None
        elif tag in ("h1", "h2", "h3") and self._heading is not None:
            self.headings.append("".join(self._heading).strip())
            self._heading = None

    def handle_data(self, data: str) -> None:
        self.text.append(data)
        if self._cell is not None:
            self._cell.append(data)
        if self._heading is not None:
            self._heading.append(data)

    def table_with(self, first_header: str, having: str | None = None) -> list[list[str]]:
        """The first table whose first column is ``first_header`` (and that has a column
        ``having``)."""
        return next(t for t in self.tables if t and t[0] and t[0][0] == first_header
                    and (having is None or having in t[0]))


def parse_html(path: Path) -> Page:
    page = Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


def md_tables(text: str) -> list[list[list[str]]]:
    """GitHub-style tables of a Markdown text, cells unescaped."""
    tables, current = [], None
    for line in text.splitlines():
        if line.startswith("|"):
            cells = re.split(r"(?<!\\)\|", line.strip())[1:-1]
            cells = [re.sub(r"\\(.)", r"\1", c.strip()) for c in cells]
            if current is None:
                current = []
                tables.append(current)
            if not all(re.fullmatch(r"-+:?", c) for c in cells):
                current.append(cells)
        else:
            current = None
    return tables


# --------------------------------------------------------------------------- the files


#: The tests that share the regenerated reports run on one worker.
FRESH_GROUP = pytest.mark.xdist_group("fresh-reports")


@FRESH_GROUP
def test_every_file_is_written(fresh: Path, committed: Path) -> None:
    assert len(SHIPPED) == 11 and len(LINE) == 6 and set(FRESH) <= set(SHIPPED)
    for problem in FRESH:
        assert {p.name for p in folder(fresh, problem).iterdir()} == files_of(problem)
    for problem in SHIPPED:
        assert {p.name for p in folder(committed, problem).iterdir()} == files_of(problem)
    assert not [p for p in fresh.iterdir() if p.name.startswith(".")]


@pytest.mark.parametrize("problem", PLANE)
def test_certificate_values_match_the_query_api(committed: Path, problem: str) -> None:
    doc = json.loads((folder(committed, problem) / "certificate.json").read_text())
    p = load_problem(ROOT / problem)
    region = certified_region(p)
    task = p.requirements.region
    assert doc["schema_version"] == 1
    assert doc["kind"] == "certify-certificate"
    assert doc["problem"]["sha256"] == p.sha256
    assert doc["problem"]["file"] == problem
    assert doc["method"] == p.method
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", doc["date"])  # fresh: EPOCH_DATE
    assert doc["region"]["area"] == pytest.approx(region.area, rel=1e-12)
    # By hand: the pieces' listed vertices give the area.
    by_hand = sum(shoelace(np.array(piece["vertices"])) for piece in doc["region"]["pieces"])
    assert by_hand == pytest.approx(doc["region"]["area"], rel=1e-9)
    q = doc["queries"]
    assert q["chebyshev"]["radius"] == pytest.approx(chebyshev(region).radius, rel=1e-9)
    assert q["box"]["area"] == pytest.approx(largest_box(region).area, rel=1e-9)
    assert q["max-eta"]["eta"] == pytest.approx(max_eta(region, task).eta, rel=1e-9)
    assert q["max-disturbance"]["scale"] == pytest.approx(
        max_disturbance(region, task).scale, rel=1e-9)
    assert q["margin"]["min_tension"] == pytest.approx(margin(region, task).min_tension,
                                                       rel=1e-9)
    m = doc["metrics"]
    assert m["area"]["value"] == pytest.approx(region.area, rel=1e-12)
    assert m["tension_margin"]["value"] == pytest.approx(q["margin"]["min_tension"])
    expected = check_problem(p)
    assert [r["name"] for r in doc["requirements"]] == [r.name for r in expected.results]
    assert [r["result"] for r in doc["requirements"]] == ["pass"] * len(expected.results)
    assert doc["result"] == "pass"
    by_method = {d["method"]: d for d in doc["methods"]}
    assert set(by_method) == set(METHODS)
    for method in METHODS:
        assert by_method[method]["area"] == pytest.approx(
            certified_region(p, method).area, rel=1e-12)


def test_readme_example_area_and_vertices(committed: Path) -> None:
    """The README prints the F3 paper region's vertices; their area is the certificate's."""
    doc = json.loads((folder(committed, XY_F3) / "certificate.json").read_text())
    first = np.array([[0, 0], [0.133, 0], [0.04774, 0.1477], [0, 0.1477]])
    assert 4 * shoelace(first) == pytest.approx(doc["region"]["area"], rel=2e-3)
    assert doc["region"]["area"] == pytest.approx(0.053376, abs=5e-7)


def test_disturbance_levels_match_the_region_api(committed: Path) -> None:
    doc = json.loads((folder(committed, XY_F3) / "certificate.json").read_text())
    p = load_problem(ROOT / XY_F3)
    levels = doc["disturbance_levels"]
    assert [lv["force"][:2] for lv in levels] == [[0, 0], [1.5, 1.5], [3, 3], [4.5, 4.5]]
    assert [lv["file_level"] for lv in levels] == [False, False, True, False]
    for lv in levels:
        area = certified_region(p.with_force(tuple(lv["force"]))).area
        assert lv["area"] == pytest.approx(area, rel=1e-12)
    # More disturbance, less certified area.
    areas = [lv["area"] for lv in levels]
    assert areas == sorted(areas, reverse=True)


@pytest.mark.parametrize("problem", SHIPPED)
def test_every_report_has_every_section(committed: Path, problem: str) -> None:
    p = load_problem(ROOT / problem)
    for name in ("index.html", "index.md"):
        path = folder(committed, problem) / name
        headings = (parse_html(path).headings if name.endswith("html") else
                    [line.lstrip("#").strip() for line in path.read_text().splitlines()
                     if line.startswith("#")])
        assert headings[0] == f"Certification report: {p.name}"
        for section in ("Provenance", "Problem parameters", "Certified region",
                        "Query answers", "Requirements", "Bound methods compared",
                        "Disturbance levels", "Validation by simulation"):
            assert section in headings, (name, section)
    params = dict(r[:2] for r in parse_html(folder(committed, problem) / "index.html")
                  .table_with("parameter")[1:])
    assert params["motion.kind"] == p.motion.kind
    assert params["requirements.region"] == p.requirements.region.describe()
    assert ("motion.depth_range" in params) == (2 in p.motion.axes)


@pytest.mark.parametrize("problem", PLANE)
def test_html_tables_hold_the_recomputed_values(committed: Path, problem: str) -> None:
    page = parse_html(folder(committed, problem) / "index.html")
    p = load_problem(ROOT / problem)
    assert page.headings[0] == f"Certification report: {p.name}"
    for section in ("Provenance", "Problem parameters", "Certified region", "Query answers",
                    "Requirements", "Bound methods compared", "Disturbance levels",
                    "Validation by simulation"):
        assert section in page.headings
    prov = dict(row for row in page.table_with("item")[1:])
    assert prov["SHA-256"] == p.sha256
    assert prov["problem file"] == problem
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", prov["date"])
    # the committed report records the versions it was made with (a newer release may be
    # installed now): the page shows those, one per dependency
    recorded = _recorded_versions(folder(committed, problem))
    assert {name for name, _ in versions()} <= set(recorded)
    for name, _ in versions():
        assert prov[f"{name} version"] == recorded[name]
    reqs = page.table_with("requirement")
    header, rows = reqs[0], reqs[1:]
    expected = check_problem(p).results
    assert [r[0] for r in rows] == [r.name for r in expected]
    col = header.index("certified")
    for row, r in zip(rows, expected, strict=True):
        assert row[header.index("result")] == "PASS"
        if isinstance(r.certified, float):
            assert float(row[col]) == pytest.approx(r.certified, rel=1e-5)
    methods = page.table_with("method")
    mh = methods[0]
    for row in methods[1:]:
        name = row[0].split()[0]
        area = certified_region(p, name).area
        assert float(row[mh.index("area (m²)")]) == pytest.approx(area, rel=1e-5)


@pytest.mark.parametrize("problem", PLANE)
def test_markdown_tables_hold_the_recomputed_values(committed: Path, problem: str) -> None:
    text = (folder(committed, problem) / "index.md").read_text(encoding="utf-8")
    p = load_problem(ROOT / problem)
    assert text.startswith(f"# Certification report: {p.name}\n")
    tables = md_tables(text)
    pieces = next(t for t in tables if t[0][0] == "quadrant")
    region = certified_region(p)
    assert len(pieces) - 1 == len(region.pieces)
    total = sum(float(row[2]) for row in pieces[1:])
    assert total == pytest.approx(region.area, rel=1e-5)
    methods = next(t for t in tables if t[0][0] == "method" and "area (m²)" in t[0])
    for row in methods[1:]:
        name = row[0].split()[0]
        assert float(row[1]) == pytest.approx(certified_region(p, name).area, rel=1e-5)
    # Every figure is linked, and exists beside the file.
    for name in FIGURES:
        assert f"]({name}.svg)" in text


@pytest.mark.parametrize("problem", SHIPPED)
def test_images_are_embedded_and_valid(committed: Path, problem: str) -> None:
    base = folder(committed, problem)
    page = parse_html(base / "index.html")
    names = figures_of(problem)
    assert len(page.images) == len(names)
    for img, name in zip(page.images, names, strict=True):
        src = img["src"] or ""
        assert src.startswith("data:image/svg+xml;base64,")
        data = base64.b64decode(src.split(",", 1)[1])
        assert data == (base / f"{name}.svg").read_bytes()
        svg = ElementTree.fromstring(data)
        assert svg.tag == "{http://www.w3.org/2000/svg}svg"
        assert (svg.get("width"), svg.get("height")) == ("460.8pt", "403.2pt")  # 6.4 x 5.6 in
        assert b"<dc:date>" not in data
    # Self-contained: nothing fetched from a network.
    html = (base / "index.html").read_text()
    assert not re.search(r"""(src|href)=["']https?:""", html)
    assert "<script" not in html


def test_validation_finds_no_certified_failure(committed: Path) -> None:
    from certify.simulate import simulate

    for problem in PLANE:
        doc = json.loads((folder(committed, problem) / "certificate.json").read_text())
        v = doc["validation"]
        assert v["available"] is True
        assert v["failed_points"] == 0 and v["failed_set_points"] == []
        p = load_problem(ROOT / problem)
        for entry in v["per_method"]:
            assert entry["simulated_points"] > 0
            region = certified_region(p, entry["method"])
            at = np.array([entry["lowest_at"]])
            assert region.contains_points(at)[0]
            again = simulate(p, at)
            assert again.min_tension[0] == pytest.approx(entry["lowest_tension_N"], rel=1e-9)
        boundary = np.array(v["simulated_safe_boundary"]["vertices"])
        assert shoelace(boundary) == pytest.approx(v["simulated_safe_boundary"]["area"],
                                                   rel=1e-9)


# --------------------------------------------------------------------------- one-axis motion


def certificate_of(base: Path, problem: str) -> dict[str, Any]:
    return json.loads((folder(base, problem) / "certificate.json").read_text())


def as_intervals(spans: list[tuple[float, float]]) -> list[list[float | None]]:
    return [[lo if np.isfinite(lo) else None, hi if np.isfinite(hi) else None]
            for lo, hi in spans]


def printed_single_axis_reach(p: Any) -> float:
    """How far the paper method certifies motion along x or y alone, from a start at the
    origin, by hand: the paper's box (position between start and set-point, σe in
    [−λ²D − f, 3f + η]) substituted into N_i = z_c n_i·e + g (n_i·p + a) ≥ 0 with the
    held axis at rest (its disturbance bound zero).  For a cable with n_ij < 0 the
    worst state is the set-point with e at its maximum: D ≤ a/|n_ij| − z_c(3f + η)/g;
    with n_ij > 0, the start with e at its minimum: D ≤ (g a/(z_c n_ij) − f)/λ²."""
    axis = p.motion.axes[0]
    a, g, zc = p.robot.base_half_edge, p.robot.gravity, p.motion.depth
    lam, eta = p.controller.surface_slope[axis], p.controller.reaching_rate[axis]
    f = p.disturbance.force[axis] / p.robot.mass
    reach = []
    for n in NORMALS[:, axis]:
        if n < 0:
            reach.append(a / -n - zc * (3 * f + eta) / g)
        elif n > 0:
            reach.append((g * a / (zc * n) - f) / lam ** 2)
    return min(reach)


@pytest.mark.parametrize("problem", HORIZONTAL)
def test_intervals_are_the_printed_single_axis_form(committed: Path, problem: str) -> None:
    doc = certificate_of(committed, problem)
    p = load_problem(ROOT / problem)
    assert p.motion.start == (0.0, 0.0, 1.0) and p.method == "paper"
    reach = printed_single_axis_reach(p)
    (lo, hi), = doc["region"]["intervals"]
    assert (lo, hi) == pytest.approx((-reach, reach), rel=1e-9)
    assert doc["region"]["length"] == pytest.approx(2 * reach, rel=1e-9)
    assert doc["metrics"]["area"]["value"] == pytest.approx(2 * reach, rel=1e-9)
    # Figs. 3 and 4: the disturbance shrinks the interval.
    if p.disturbance.force == (0.0, 0.0, 0.0):
        other = load_problem(ROOT / problem.replace("-F0", "-F3"))
        assert printed_single_axis_reach(other) < reach


@pytest.mark.parametrize("problem", LINE)
def test_line_certificate_matches_the_query_api(committed: Path, problem: str) -> None:
    doc = certificate_of(committed, problem)
    p = load_problem(ROOT / problem)
    region = certified_set(p)
    assert doc["region"]["intervals"] == as_intervals(region.intervals)
    by_method = {d["method"]: d for d in doc["methods"]}
    assert set(by_method) == set(METHODS)
    for method in METHODS:
        other = certified_set(p, method)
        entry = by_method[method]
        assert entry["intervals"] == as_intervals(other.intervals)
        assert entry["length"] == other.length                    # None when unbounded
        # The tension bound along the axis: the margin query per cell, inside the set,
        # at or above the tension minimum.
        prof = entry["tension_lower_bound_along_axis"]
        cells, bounds = prof["cells"], prof["min_tension_N"]
        assert len(cells) == len(bounds) >= 20
        assert other.contains_points(np.array(cells).ravel()).all()
        for k in (0, len(cells) // 2, len(cells) - 1):
            want = margin(other, Box((tuple(cells[k]),))).min_tension
            assert bounds[k] == pytest.approx(want, rel=1e-12, abs=1e-12)
        assert min(bounds) >= p.tension_limits.minimum - 1e-9
        assert prof["lowest_N"] == pytest.approx(min(bounds))
    task = p.requirements.region
    q = doc["queries"]
    assert q["margin"]["min_tension"] == pytest.approx(margin(region, task).min_tension)
    assert q["max-eta"]["eta"] == pytest.approx(max_eta(region, task).eta, rel=1e-9)
    window = doc["axis_window"]
    assert window["axis"] == "xyz"[p.motion.axes[0]]
    assert np.isfinite(window["lower"]) and np.isfinite(window["upper"])
    for lo, hi in region.intervals:
        assert window["lower"] <= max(lo, window["lower"]) < min(hi, window["upper"])


@pytest.mark.parametrize("problem", VERTICAL)
def test_vertical_motion_reproduces_eq33(committed: Path, problem: str) -> None:
    """Eq. 33: downward motion is certified for every depth iff η ≤ g − 3F_z/m."""
    doc = certificate_of(committed, problem)
    p = load_problem(ROOT / problem)
    task = p.requirements.region
    assert task.lower[0] >= p.motion.depth                    # a downward requirement
    bound = p.robot.gravity - 3 * p.disturbance.force[2] / p.robot.mass
    assert doc["queries"]["max-eta"]["eta"] == pytest.approx(bound, rel=1e-8)
    assert doc["metrics"]["reaching_rate"]["value"] == pytest.approx(bound, rel=1e-8)
    # Downward: unbounded, so no length anywhere, and the set reaches to z_d = ∞.
    assert doc["region"]["status"] == "unbounded"
    assert doc["region"]["intervals"][-1][1] is None
    assert doc["region"]["length"] is None and doc["metrics"]["area"]["status"] == "unbounded"
    assert all(m["length"] is None for m in doc["methods"])
    assert doc["axis_window"]["unbounded_above"] is True
    page = parse_html(folder(committed, problem) / "index.html")
    text = " ".join("".join(page.text).split())
    assert f"g − 3F_z/m = {bound:.6g} m/s²" in text and "the condition holds" in text
    segments = page.table_with("direction of motion")
    down = next(r for r in segments[1:] if r[0].startswith("+1"))
    assert down[1:] == ["unbounded", f"[{p.motion.depth:g}, ∞)", "unbounded"]
    methods = page.table_with("method", having="length (m)")
    assert all(row[methods[0].index("length (m)")] == "unbounded" for row in methods[1:])
    levels = next(t for t in page.tables if t[0][0].startswith("disturbance bound"))
    assert all(row[levels[0].index("length (m)")] == "unbounded" for row in levels[1:])
    # No number is ever printed for an unbounded length, and no "inf".
    for name in ("index.md", "index.html"):
        assert not re.search(r"\binf\b", (folder(committed, problem) / name).read_text())
    md = (folder(committed, problem) / "index.md").read_text()
    for table in md_tables(md):
        if "length (m)" in table[0]:
            col = table[0].index("length (m)")
            for row in table[1:]:
                if "∞" in " ".join(row):
                    assert row[col] == "unbounded", row


@pytest.mark.parametrize("problem", LINE)
def test_line_validation_holds_against_simulation(committed: Path, problem: str) -> None:
    from certify.simulate import simulate

    doc = certificate_of(committed, problem)
    p = load_problem(ROOT / problem)
    v = doc["validation"]
    assert v["available"] is True and v["failed_points"] == 0
    interval = v["simulated_safe_interval"]
    assert interval["lower"] <= p.motion.start_set_point[0] <= interval["upper"]
    if interval["lower_never_fails"] or interval["upper_never_fails"]:
        assert interval["length"] is None
    else:
        assert interval["length"] == pytest.approx(interval["upper"] - interval["lower"])
    for entry in v["per_method"]:
        region = certified_set(p, entry["method"])
        assert entry["simulated_points"] > 0
        at = np.array(entry["lowest_at"])
        assert region.contains_points(at)[0]
        again = simulate(p, at.reshape(1, 1))
        assert again.min_tension[0] == pytest.approx(entry["lowest_tension_N"], rel=1e-9)
    # The certified tension bound of a cell is a lower bound on the simulated tension there.
    paper = next(m for m in doc["methods"] if m["method"] == "paper")
    prof = paper["tension_lower_bound_along_axis"]
    picks = np.linspace(0, len(prof["cells"]) - 1, 5).round().astype(int)
    mids = np.array([np.mean(prof["cells"][k]) for k in picks])
    sim = simulate(p, mids.reshape(-1, 1))
    bounds = np.array([prof["min_tension_N"][k] for k in picks])
    assert np.all(sim.min_tension >= bounds - 1e-9)
    page = parse_html(folder(committed, problem) / "index.html")
    table = next(t for t in page.tables if "below the certified tension bound" in t[0])
    assert all(row[table[0].index("below the certified tension bound")] == "0"
               for row in table[1:])


def test_line_samples_stay_inside_and_within_the_window() -> None:
    p = load_problem(ROOT / VERTICAL[0])
    region = certified_set(p)
    window = axis_window(p, [region])
    assert window.open_upper and not window.open_lower
    pts = line_sample_points(region, window)
    assert region.contains_points(pts).all()
    assert pts.min() > region.intervals[0][0] and pts.max() < window.upper
    assert pts.max() == pytest.approx(window.upper, rel=1e-5)


# --------------------------------------------------------------------------- x-y-z motion


@pytest.mark.parametrize("problem", VOLUME)
def test_slice_areas_are_the_areas_of_the_slice_polygons(committed: Path, problem: str) -> None:
    doc = certificate_of(committed, problem)
    p = load_problem(ROOT / problem)
    region = certified_set(p)
    slices = doc["region"]["slices"]
    assert len(slices) == 7
    assert [s["depth"] for s in slices] == pytest.approx(list(region.default_depths()))
    for entry in slices:
        polys = [shapely.Polygon(piece["vertices"]) for piece in entry["pieces"]
                 if piece["vertices"] and len(piece["vertices"]) >= 3]
        by_hand = shapely.union_all(polys).area
        assert by_hand == pytest.approx(entry["area"], rel=1e-9)
        assert sum(shoelace(np.array(piece["vertices"])) for piece in entry["pieces"]
                   if piece["vertices"]) == pytest.approx(entry["area"], rel=1e-9)
        assert region.slice(entry["depth"]).area == pytest.approx(entry["area"], rel=1e-12)
    for m in doc["methods"]:
        other = certified_set(p, m["method"])
        for s in m["slice_areas"][::4]:
            assert s["area"] == pytest.approx(other.slice(s["depth"]).area, rel=1e-12)
    # The HTML slice table says the same, for every method.
    page = parse_html(folder(committed, problem) / "index.html")
    table = page.table_with("depth z_d (m)")
    header = table[0]
    for row, entry in zip(table[1:], slices, strict=True):
        assert float(row[0]) == pytest.approx(entry["depth"], rel=1e-5)
        assert float(row[header.index("paper area (m²)")]) == pytest.approx(entry["area"],
                                                                         rel=1e-5)
        for method in METHODS:
            area = certified_set(p, method).slice(entry["depth"]).area
            assert float(row[header.index(f"{method} area (m²)")]) == pytest.approx(area,
                                                                                  rel=1e-5)
    # Fig. 5: the feasible x-y area decreases with increasing depth (below the start).
    below = [s["area"] for s in slices if s["depth"] >= p.motion.depth]
    assert below == sorted(below, reverse=True) and below[-1] < below[0]


@pytest.mark.parametrize("problem", VOLUME)
def test_xyz_box_queries_and_undefined_answers(committed: Path, problem: str) -> None:
    doc = certificate_of(committed, problem)
    p = load_problem(ROOT / problem)
    region = certified_set(p)
    box = doc["queries"]["box"]
    lower, upper = np.array(box["lower"]), np.array(box["upper"])
    assert len(lower) == 3
    assert box["area"] == pytest.approx(float(np.prod(upper - lower)), rel=1e-12)
    assert contains(region, Box(tuple(zip(lower, upper, strict=True)))).certified
    zlo, zhi = p.motion.depth_range
    assert zlo <= lower[2] < upper[2] <= zhi
    for kind in ("chebyshev", "project"):
        assert doc["queries"][kind] == {"kind": kind, "defined": False,
                                        "reason": "not defined for x-y-z motion"}
    assert all(m["chebyshev"]["defined"] is False for m in doc["methods"])
    task = p.requirements.region
    q = doc["queries"]
    assert q["margin"]["min_tension"] == pytest.approx(margin(region, task).min_tension)
    assert q["max-disturbance"]["scale"] == pytest.approx(
        max_disturbance(region, task).scale, rel=1e-9)
    page = parse_html(folder(committed, problem) / "index.html")
    answers = {r[0]: r for r in page.table_with("query")[1:]}
    assert answers["chebyshev"][2] == answers["project"][2] == "not defined for x-y-z motion"
    methods = page.table_with("method", having="largest box volume (m³)")
    col = methods[0].index("largest box volume (m³)")
    assert float(methods[1][col]) == pytest.approx(box["area"], rel=1e-5)
    assert "Chebyshev radius (m)" not in methods[0]


@pytest.mark.parametrize("problem", VOLUME)
def test_xyz_validation_holds_against_simulation(committed: Path, problem: str) -> None:
    from certify.simulate import simulate

    doc = certificate_of(committed, problem)
    p = load_problem(ROOT / problem)
    v = doc["validation"]
    assert v["available"] is True and v["failed_points"] == 0
    depths = [b["depth"] for b in v["simulated_safe_boundaries"]]
    assert depths == [0.5, p.motion.depth, 2.0]
    for b in v["simulated_safe_boundaries"]:
        assert shoelace(np.array(b["vertices"])) == pytest.approx(b["area"], rel=1e-9)
    for entry in v["per_method"]:
        at = np.array([entry["lowest_at"]])
        assert certified_set(p, entry["method"]).contains_points(at)[0]
        again = simulate(p, at)
        assert again.min_tension[0] == pytest.approx(entry["lowest_tension_N"], rel=1e-9)


@pytest.mark.slow
def test_prism_requirement_is_reported(write_toml: Any, tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str],
                                       monkeypatch: pytest.MonkeyPatch) -> None:
    """A prism requirement of an x-y-z motion: in the tables, the figures and the
    certificate.  The largest 3-D box (slow) is replaced by an empty answer here."""
    from certify.queries import BoxAnswer
    from certify.vocabulary import Status

    text = (ROOT / VOLUME[0]).read_text().replace(
        "region = { box = [[0.0, 0.05], [0.0, 0.05], [1.0, 1.5]] }",
        "region = { polygon = [[0.0, 0.0], [0.05, 0.0], [0.0, 0.05]], depth = [0.8, 1.5] }")
    path = write_toml(text, "prism.toml")

    def no_box(region: Any) -> BoxAnswer:
        return BoxAnswer(status=Status.EMPTY, region=region, lower=None, upper=None,
                         how="skipped by the test")

    monkeypatch.setattr(facts_module, "largest_box", no_box)
    assert run(["report", str(path), "-o", str(tmp_path)], capsys)[0] == 0
    out = tmp_path / "prism"
    assert {f.name for f in out.iterdir()} == files_of(VOLUME[0], validated=False)
    p = load_problem(path)
    doc = json.loads((out / "certificate.json").read_text())
    assert doc["parameters"]["requirements"]["region"] == {
        "polygon": [[0.0, 0.0], [0.05, 0.0], [0.0, 0.05]], "depth": [0.8, 1.5]}
    assert doc["queries"]["margin"]["min_tension"] == pytest.approx(
        margin(certified_set(p), p.requirements.region).min_tension)
    page = parse_html(out / "index.html")
    params = dict(r[:2] for r in page.table_with("parameter")[1:])
    assert params["requirements.region"] == "prism: polygon with 3 vertices x depth [0.8, 1.5]"
    reqs = {r[0]: r for r in page.table_with("requirement")[1:]}
    assert reqs["region"][5] == "PASS" and reqs["region"][6] == params["requirements.region"]
    assert len(page.images) == 5


@pytest.mark.slow
def test_empty_line_region_still_gives_a_report(write_toml: Any, tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    text = (ROOT / HORIZONTAL[1]).read_text().replace("force = [3.0, 0.0, 0.0]",
                                                      "force = [300.0, 0.0, 0.0]")
    path = write_toml(text, "empty.toml")
    assert run(["report", str(path), "-o", str(tmp_path)], capsys)[0] == 1  # fails, as check
    doc = json.loads((tmp_path / "empty" / "certificate.json").read_text())
    assert certified_set(load_problem(path)).intervals == []
    assert doc["region"]["status"] == "empty" and doc["region"]["intervals"] == []
    assert doc["result"] == "fail"
    page = parse_html(tmp_path / "empty" / "index.html")
    assert "certifies no set-point" in "".join(page.text)
    assert len(page.images) == 3


# --------------------------------------------------------------------------- determinism


def differing_lines(a: bytes, b: bytes) -> list[tuple[str, str]]:
    la, lb = a.decode().splitlines(), b.decode().splitlines()
    assert len(la) == len(lb)
    return [(x, y) for x, y in zip(la, lb, strict=True) if x != y]


@FRESH_GROUP
def test_identical_inputs_differ_only_in_the_date_line(fresh: Path, tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1800000000")
    problem = VERTICAL[-1]                # quick to report; the others by the next test
    assert main(["report", problem, "-o", str(tmp_path), "--validate", "-q"]) == 0
    a, b = folder(fresh, problem), folder(tmp_path, problem)
    for name in sorted(files_of(problem)):
        old, new = (a / name).read_bytes(), (b / name).read_bytes()
        if name.endswith(".svg"):
            assert old == new, name
            continue
        diff = differing_lines(old, new)
        assert len(diff) == 1, (name, diff)
        assert EPOCH_DATE in diff[0][0] and "2027-01-15T08:00:00Z" in diff[0][1]


def _recorded_versions(base: Path) -> dict[str, str]:
    doc = json.loads((base / "certificate.json").read_text())
    return doc["versions"]


#: The command the committed reports were written with.
REGENERATE = "certify report problems/*.toml --validate -o reports"


def assert_up_to_date(fresh: Path, problems: tuple[str, ...]) -> None:
    """Regenerating the committed reports of ``problems`` changes nothing but the
    date line.  Regenerate with :data:`REGENERATE` from the repository root."""
    committed = ROOT / "reports"
    for problem in SHIPPED:
        assert (folder(committed, problem) / "certificate.json").exists(), \
            f"reports/{Path(problem).stem} is missing; run: {REGENERATE}"
    stale = {p.name for p in committed.iterdir()} - {Path(p).stem for p in SHIPPED}
    assert not stale, f"reports/ holds reports of no shipped problem: {sorted(stale)}"
    for problem in problems:
        old = json.loads((folder(committed, problem) / "certificate.json").read_text())
        new = json.loads((folder(fresh, problem) / "certificate.json").read_text())
        assert old["problem"]["sha256"] == new["problem"]["sha256"], \
            f"reports/{Path(problem).stem} is of an older problem file: regenerate it"
        # Whatever the dependency versions, the numbers hold.
        for key, metric in new["metrics"].items():
            assert old["metrics"][key]["status"] == metric["status"]
            if metric["value"] is not None:
                assert old["metrics"][key]["value"] == pytest.approx(metric["value"], rel=1e-6)
        assert old["validation"]["failed_points"] == 0
    if _recorded_versions(folder(committed, XY_F0)) != dict(versions()):
        pytest.skip("the committed reports were generated with other dependency versions; "
                    "byte comparison needs the same ones (the numbers were compared)")
    for problem in problems:
        a, b = folder(committed, problem), folder(fresh, problem)
        assert {p.name for p in a.iterdir()} == files_of(problem)
        for name in sorted(files_of(problem)):
            old, new = (a / name).read_bytes(), (b / name).read_bytes()
            if old == new:
                continue
            assert not name.endswith(".svg"), \
                f"reports/{a.name}/{name} is stale: run {REGENERATE}"
            diff = differing_lines(old, new)
            assert len(diff) == 1 and EPOCH_DATE in diff[0][1], \
                f"reports/{a.name}/{name} is stale: run {REGENERATE}"


@FRESH_GROUP
def test_committed_reports_are_up_to_date(fresh: Path) -> None:
    assert_up_to_date(fresh, FRESH)


@pytest.mark.slow
def test_every_committed_report_is_up_to_date(tmp_path: Path) -> None:
    rest = tuple(p for p in SHIPPED if p not in FRESH)
    assert_up_to_date(regenerate(tmp_path, rest), rest)


# --------------------------------------------------------------------------- escaping


HOSTILE_NAME = '<script>alert("x")</script> & <b>bold</b> | *star* _u_'
HOSTILE_SOURCE = "<img src=x onerror=alert(1)> [link](http://example.invalid) `tick`"


def test_a_report_simulates_only_when_asked(write_toml: Any, tmp_path: Path,
                                            monkeypatch: pytest.MonkeyPatch,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    """Without ``--validate`` nothing is simulated and the report says how to get the
    validation; with it, the validation is what the simulation returned."""
    path = write_toml((ROOT / XY_F3).read_text(), "one.toml")

    def never(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("simulated without --validate")

    monkeypatch.setattr(facts_module, "validate", never)
    assert run(["report", str(path), "-o", str(tmp_path / "plain"), "-q"], capsys)[0] == 0
    plain = tmp_path / "plain" / "one"
    assert {p.name for p in plain.iterdir()} == FILES
    doc = json.loads((plain / "certificate.json").read_text())
    assert doc["validation"] == {"available": False, "reason": NOT_SIMULATED}
    assert "--validate" in NOT_SIMULATED

    calls: list[str] = []

    def simulated(problem: Any, regions: Any, **kwargs: Any) -> Any:
        calls.append(str(problem.path))
        return unavailable("what the test's simulation said")

    monkeypatch.setattr(facts_module, "validate", simulated)
    argv = ["report", str(path), "-o", str(tmp_path / "checked"), "--validate", "-q"]
    assert run(argv, capsys)[0] == 0
    assert calls == [str(path)]
    doc = json.loads((tmp_path / "checked" / "one" / "certificate.json").read_text())
    assert doc["validation"] == {"available": False, "reason": "what the test's simulation said"}


def hostile_problem(write_toml: Any) -> Path:
    text = (ROOT / XY_F3).read_text(encoding="utf-8")
    text = re.sub(r'^name = .*$', f"name = {json.dumps(HOSTILE_NAME)}", text, flags=re.M)
    text = re.sub(r'^source = .*$', f"source = {json.dumps(HOSTILE_SOURCE)}", text, flags=re.M)
    return write_toml(text, "hostile.toml")


def test_problem_text_is_escaped_in_html(write_toml: Any, tmp_path: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    path = hostile_problem(write_toml)
    code, _, _ = run(["report", str(path), "-o", str(tmp_path / "out")], capsys)
    assert code == 0
    html_path = tmp_path / "out" / "hostile" / "index.html"
    page = parse_html(html_path)
    assert "script" not in page.tags and "b" not in page.tags
    assert len(page.images) == 4                     # the figures only, no injected <img>
    assert page.headings[0] == f"Certification report: {HOSTILE_NAME}"
    params = dict((r[0], r[1]) for r in page.table_with("parameter")[1:])
    assert params["name"] == HOSTILE_NAME and params["source"] == HOSTILE_SOURCE
    assert f"validation: not available ({NOT_SIMULATED})" in "".join(page.text)


@pytest.mark.slow
def test_problem_text_is_escaped_in_markdown(write_toml: Any, tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    path = hostile_problem(write_toml)
    assert run(["report", str(path), "-o", str(tmp_path / "out")], capsys)[0] == 0
    text = (tmp_path / "out" / "hostile" / "index.md").read_text(encoding="utf-8")
    # No unescaped markup or link syntax survives.
    assert not re.search(r"(?<!\\)[<>]", text)
    assert not re.search(r"(?<!\\)\]\(http", text)
    params = next(t for t in md_tables(text) if t[0][0] == "parameter")
    assert all(len(row) == 3 for row in params)      # the | in the name did not split a cell
    values = {row[0]: row[1] for row in params}
    assert values["name"] == HOSTILE_NAME and values["source"] == HOSTILE_SOURCE
    doc = json.loads((tmp_path / "out" / "hostile" / "certificate.json").read_text())
    assert doc["problem"]["name"] == HOSTILE_NAME
    assert doc["validation"] == {"available": False, "reason": NOT_SIMULATED}
    assert not (tmp_path / "out" / "hostile" / "validation.svg").exists()


# --------------------------------------------------------------------------- atomicity


@pytest.mark.slow
def test_failed_build_leaves_previous_reports_intact(write_toml: Any, tmp_path: Path,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    first = write_toml((ROOT / XY_F3).read_text(), "one.toml")
    second = write_toml((ROOT / XY_F0).read_text(), "two.toml")
    out = tmp_path / "out"
    (out / "one").mkdir(parents=True)
    (out / "one" / "index.md").write_text("previous report\n")
    (out / "one" / "certificate.json").write_text("{}\n")
    calls = []
    real = facts_module.gather

    def failing(problem: Any, progress: Any = None, **kw: Any) -> Any:
        calls.append(problem.path)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(problem, progress, **kw)

    monkeypatch.setattr("certify.report.writer.gather", failing)
    # one worker: in this process, where the patch is; Ctrl-C is exit 130, one line
    assert main(["report", str(first), str(second), "-o", str(out), "--workers", "1"]) == 130
    assert calls == [str(first), str(second)]
    assert [p.name for p in out.iterdir()] == ["one"]
    assert sorted(p.name for p in (out / "one").iterdir()) == ["certificate.json", "index.md"]
    assert (out / "one" / "index.md").read_text() == "previous report\n"


@pytest.mark.slow
def test_interrupted_write_leaves_previous_folder_intact(write_toml: Any, tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str],
                                                         monkeypatch: pytest.MonkeyPatch
                                                         ) -> None:
    path = write_toml((ROOT / XY_F3).read_text(), "one.toml")
    out = tmp_path / "out"
    (out / "one").mkdir(parents=True)
    (out / "one" / "index.md").write_text("previous report\n")
    (out / "one" / "certificate.json").write_text("{}\n")
    written = []
    real = Path.write_bytes

    def flaky(self: Path, data: bytes) -> int:
        written.append(self.name)
        if len(written) == 3:
            raise OSError(28, "No space left on device")
        return real(self, data)

    monkeypatch.setattr(Path, "write_bytes", flaky)
    code, stdout, err = run(["report", str(path), "-o", str(out)], capsys)
    assert (code, stdout) == (2, "")
    assert err.startswith(f"error: {out / 'one'}: cannot be written (No space left on device)")
    assert len(err.splitlines()) == 1
    assert [p.name for p in out.iterdir()] == ["one"]
    assert (out / "one" / "index.md").read_text() == "previous report\n"


@pytest.mark.slow
def test_replaced_folder_holds_only_the_new_files(write_toml: Any, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    path = write_toml((ROOT / XY_F3).read_text(), "one.toml")
    out = tmp_path / "out"
    (out / "one").mkdir(parents=True)
    (out / "one" / "certificate.json").write_text("{}")
    (out / "one" / "old-figure.png").write_text("old")
    code, stdout, _ = run(["report", str(path), "-o", str(out)], capsys)
    assert code == 0
    assert stdout.splitlines() == [str(out / "one" / "index.html")]
    assert {p.name for p in (out / "one").iterdir()} == FILES
    assert [p.name for p in out.iterdir()] == ["one"]


def test_a_folder_certify_did_not_write_is_never_replaced(write_toml: Any, tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    path = write_toml((ROOT / XY_F3).read_text(), "one.toml")
    out = tmp_path / "out"
    (out / "one").mkdir(parents=True)
    (out / "one" / "notes.txt").write_text("mine")
    code, stdout, err = run(["report", str(path), "-o", str(out)], capsys)
    assert (code, stdout) == (2, "")
    assert err == (f"error: {out / 'one'}: holds files a report does not write (notes.txt); "
                   "move it away or choose another -o\n")
    assert [p.name for p in (out / "one").iterdir()] == ["notes.txt"]


# --------------------------------------------------------------------------- errors


def test_bad_problem_file_exits_2_and_writes_nothing(write_toml: Any, tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    good = write_toml((ROOT / XY_F3).read_text(), "good.toml")
    bad = write_toml((ROOT / XY_F3).read_text().replace("mass = 11.68", "mass = -1"),
                     "bad.toml")
    code, out, err = run(["report", str(good), str(bad), "-o", str(tmp_path / "out")], capsys)
    assert code == 2 and out == ""
    assert err == f"error: {bad}: {out_of_range('robot.mass', '-1')}\n"
    assert not (tmp_path / "out").exists()


def test_missing_problem_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(["report", str(tmp_path / "nope.toml"), "-o", str(tmp_path)], capsys)
    assert (code, out) == (2, "")
    assert err == f"error: {tmp_path / 'nope.toml'}: no such file\n"


def test_output_that_is_a_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "file"
    target.write_text("keep")
    code, out, err = run(["report", str(ROOT / XY_F3), "-o", str(target)], capsys)
    assert (code, out) == (2, "")
    assert err == f"error: -o {target}: {target} is a file, expected a folder\n"
    assert target.read_text() == "keep"


def test_two_problems_with_one_folder_exit_2(tmp_path: Path, write_toml: Any,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    a = tmp_path / "a"
    b = tmp_path / "b"
    a.mkdir()
    b.mkdir()
    (a / "x.toml").write_text((ROOT / XY_F3).read_text())
    (b / "x.toml").write_text((ROOT / XY_F0).read_text())
    out = tmp_path / "out"
    code, stdout, err = run(["report", str(a / "x.toml"), str(b / "x.toml"), "-o", str(out)],
                            capsys)
    assert (code, stdout) == (2, "")
    assert err == (f"error: {a / 'x.toml'} and {b / 'x.toml'} would both write {out / 'x'}; "
                   "rename one of them\n")
    assert not out.exists()


def test_bad_source_date_epoch_exits_2(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "yesterday")
    code, out, err = run(["report", str(ROOT / XY_F3), "-o", str(tmp_path / "o")], capsys)
    assert (code, out) == (2, "")
    assert err == ("error: SOURCE_DATE_EPOCH must be a whole number of seconds since 1970, "
                   "got 'yesterday'\n")
    assert not (tmp_path / "o").exists()


def test_report_date_format() -> None:
    assert report_date({"SOURCE_DATE_EPOCH": "0"}) == "1970-01-01T00:00:00Z"
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", report_date({}))


# --------------------------------------------------------------------------- status line


class FakeTTY(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_status_line_only_on_a_terminal_and_not_quiet() -> None:
    tty, pipe, quiet = FakeTTY(), io.StringIO(), FakeTTY()
    for stream, q in ((tty, False), (pipe, False), (quiet, True)):
        line = StatusLine(stream, quiet=q)
        line.update("working")
        line.clear()
    assert tty.getvalue() == "\r\033[Kworking\r\033[K"
    assert pipe.getvalue() == "" and quiet.getvalue() == ""


@pytest.mark.slow
def test_report_is_silent_on_stderr_when_not_a_terminal(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    code, out, err = run(["report", str(ROOT / XY_F3), "-o", str(tmp_path)], capsys)
    assert code == 0 and err == ""
    assert out.splitlines() == [str(tmp_path / "acc2004-table1-xy-F3" / "index.html")]


# --------------------------------------------------------------------------- validation


def test_validation_fails_loudly_without_the_simulator(monkeypatch: pytest.MonkeyPatch
                                                       ) -> None:
    """The report calls the simulator directly: without it, an error, never 'validation
    not available'."""
    monkeypatch.setitem(sys.modules, "certify.simulate", None)
    p = load_problem(ROOT / XY_F3)
    with pytest.raises(ImportError):
        validate(p, [certified_region(p)])


def test_validation_fails_loudly_when_the_simulator_fails(monkeypatch: pytest.MonkeyPatch
                                                          ) -> None:
    """A bug in the simulator propagates out of the report."""
    def simulate(problem: Any, set_points: Any, settings: Any) -> None:
        raise TypeError("a bug in the simulator")

    monkeypatch.setitem(sys.modules, "certify.simulate", SimpleNamespace(
        simulate=simulate, SimulationSettings=SimulationSettings,
        simulated_safe_boundary=simulate))
    p = load_problem(ROOT / XY_F3)
    with pytest.raises(TypeError, match="a bug in the simulator"):
        validate(p, [certified_region(p)])


@pytest.mark.parametrize("problem", [VERTICAL[0], VOLUME[0]])
def test_validation_fails_loudly_when_the_kind_is_not_simulated(
        problem: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """A simulator without the one-axis or x-y-z interface: an error, not a guess."""
    def simulate(problem: Any, set_points: Any, settings: Any) -> SimpleNamespace:
        n = len(np.asarray(set_points))
        return SimpleNamespace(min_tension=np.ones(n), safe=np.ones(n, bool),
                               max_tension=np.ones(n), policies=("corner(+,+)",), horizon=1.0)

    monkeypatch.setitem(sys.modules, "certify.simulate", SimpleNamespace(
        simulate=simulate, SimulationSettings=SimulationSettings))
    p = load_problem(ROOT / problem)
    missing = "simulated_safe_interval" if p.motion.dimension == 1 else "simulated_safe_boundary"
    with pytest.raises(ImportError, match=missing):
        validate(p, [certified_set(p)])


def test_sample_points_lie_inside_and_reach_the_boundary() -> None:
    p = load_problem(ROOT / XY_F3)
    region = certified_region(p)
    pts = sample_points(region)
    assert len(pts) > 100
    assert region.contains_points(pts).all()
    # Some samples are within 1e-5 m of the boundary (by hand: row slack of each piece).
    slack = np.array([min(float(np.min(piece.polytope.b - piece.polytope.A @ q))
                          if piece.polytope.contains(q[None])[0] else np.inf
                          for piece in region.nonempty_pieces) for q in pts])
    assert np.sum(slack < 1e-5) >= 20


def test_import_loads_no_plotting() -> None:
    """matplotlib is loaded only when a figure is drawn (no import-time backend choice),
    Jinja2 only when a report is rendered."""
    import subprocess

    code = ("import sys, certify.report, certify.report.writer, certify.report.plots, "
            "certify.report.plots.planar, certify.report.plots.axis, "
            "certify.report.plots.volume, certify.report.plots.output, "
            "certify.report.render, certify.cli; "
            "sys.exit(1 if {'matplotlib', 'jinja2'} & set(sys.modules) else 0)")
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def report_imports() -> dict[str, set[tuple[str, str | None]]]:
    """Every certify.report module's imports (``(module, name)``; ``name`` None for
    ``import module``), anywhere in the module, read from its source."""
    import ast

    package = ROOT / "certify" / "report"
    out: dict[str, set[tuple[str, str | None]]] = {}
    for path in sorted(package.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found: set[tuple[str, str | None]] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                found |= {(a.name, None) for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                assert node.level == 0, f"{name}: relative import"
                found |= {(node.module or "", a.name) for a in node.names}
        out[name] = found
    return out


def test_report_modules_import_no_cycle_and_no_private_name() -> None:
    """The report package is layered: no import cycle among its modules, no private
    (``_name``) name taken from another certify module, matplotlib only in the
    plots and Jinja2 only in render."""
    imports = report_imports()
    graph: dict[str, set[str]] = {}
    for module, found in imports.items():
        graph[module] = set()
        for source, name in found:
            target = f"{source}.{name}" if f"{source}.{name}" in imports else source
            if target in imports and target != module:
                graph[module].add(target)
            if name and source.startswith("certify"):
                assert not (name.startswith("_") and not name.startswith("__")), \
                    f"{module} imports the private {source}.{name}"
            top = source.split(".")[0]
            if top in ("matplotlib", "mpl_toolkits"):
                assert module.startswith("certify.report.plots."), f"{module}: {source}"
            if top == "jinja2":
                assert module == "certify.report.render", f"{module}: {source}"
    done: set[str] = set()

    def visit(module: str, path: tuple[str, ...]) -> None:
        assert module not in path, "import cycle: " + " -> ".join((*path, module))
        if module in done:
            return
        for target in sorted(graph[module]):
            visit(target, (*path, module))
        done.add(module)

    for module in sorted(graph):
        visit(module, ())
    assert {"certify.report.view", "certify.report.view_xy", "certify.report.view_axis",
            "certify.report.view_volume", "certify.report.plots.style"} <= set(graph)


def test_failing_requirement_is_reported_as_fail(write_toml: Any, tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    text = (ROOT / XY_F3).read_text().replace("min_tension = 0.0", "min_tension = 100.0")
    path = write_toml(text, "strict.toml")
    code, _, _ = run(["report", str(path), "-o", str(tmp_path)], capsys)
    assert code == 1                                  # the verdict, as check gives it
    doc = json.loads((tmp_path / "strict" / "certificate.json").read_text())
    assert doc["result"] == "fail"
    p = load_problem(path)
    certified = margin(certified_region(p), p.requirements.region).min_tension
    req = {r["name"]: r for r in doc["requirements"]}["min_tension"]
    assert (req["result"], req["required"]) == ("fail", 100.0)
    assert req["margin"] == pytest.approx(certified - 100.0)
    page = parse_html(tmp_path / "strict" / "index.html")
    rows = {r[0]: r for r in page.table_with("requirement")[1:]}
    assert rows["min_tension"][5] == "FAIL"
    assert "Verdict: FAIL" in " ".join("".join(page.text).split())


def test_empty_region_still_gives_a_report(write_toml: Any, tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    text = (ROOT / XY_F3).read_text().replace("force = [3.0, 3.0, 0.0]",
                                                   "force = [60.0, 60.0, 0.0]")
    path = write_toml(text, "empty.toml")
    assert run(["report", str(path), "-o", str(tmp_path)], capsys)[0] == 1  # fails, as check
    doc = json.loads((tmp_path / "empty" / "certificate.json").read_text())
    assert certified_region(load_problem(path)).area == 0.0
    assert doc["region"]["status"] == "empty" and doc["region"]["area"] == 0.0
    assert doc["queries"]["chebyshev"]["radius"] is None
    assert doc["result"] == "fail"


def test_validation_uses_the_problem_semantics_and_tension_limits(
        write_toml: Any, monkeypatch: pytest.MonkeyPatch) -> None:
    text = (ROOT / XY_F3).read_text().replace(
        '[certify]\nmethod = "paper"',
        '[certify]\nmethod = "tight"\nswitching = "sampled"\nsample_time = 0.01\n'
        "min_tension = 1.0\nmax_tension = 150.0")
    p = load_problem(write_toml(text, "sampled.toml"))
    assert p.switching.kind == "sampled" and p.tension_limits.maximum == 150.0
    seen: list[tuple[SimulationSettings, dict[str, Any]]] = []

    def simulate(problem: Any, set_points: Any, settings: SimulationSettings) -> SimpleNamespace:
        seen.append((settings, {}))
        pts = np.asarray(set_points)
        high = np.where(pts[:, 0] > 0.05, 200.0, 100.0)      # too taut right of x = 0.05
        return SimpleNamespace(min_tension=np.full(len(pts), 5.0),
                               safe=np.ones(len(pts), bool), max_tension=high,
                               policies=("corner(+,+)",), horizon=1.0)

    def simulated_safe_boundary(problem: Any, settings: SimulationSettings,
                                **kw: Any) -> SimpleNamespace:
        seen.append((settings, kw))
        square = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
        empty = SimpleNamespace(set_points=np.zeros((0, 2)), safe=np.zeros(0, bool))
        return SimpleNamespace(vertices=square, area=2.0, method="fake", fail_side=empty,
                               safe_side=empty, star_shaped_assumption="")

    monkeypatch.setitem(sys.modules, "certify.simulate",
                        SimpleNamespace(simulate=simulate, SimulationSettings=SimulationSettings,
                                        simulated_safe_boundary=simulated_safe_boundary))
    regions = [certified_region(p, m) for m in ("tight", "phase")]
    v = validate(p, regions)
    assert v.available and v.semantics == "sampled"
    assert seen[0][0] == SimulationSettings(semantics="sampled", threshold=1.0, sample_time=0.01)
    assert seen[1][0].semantics == "sampled" and seen[1][1]["n_rays"] == 48
    for region, m in zip(regions, v.per_method, strict=True):
        pts = sample_points(region)
        assert m.n_failed == int(np.count_nonzero(pts[:, 0] > 0.05))
    assert v.n_failed > 0 and np.all(v.failed[:, 0] > 0.05)


@pytest.mark.slow
def test_inapplicable_method_is_listed_not_fatal(write_toml: Any, tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    text = (ROOT / XY_F3).read_text().replace(
        '[certify]\nmethod = "paper"',
        '[certify]\nmethod = "tight"\nswitching = "boundary_layer"\nlayer_width = 0.001')
    path = write_toml(text, "layer.toml")
    assert run(["report", str(path), "-o", str(tmp_path)], capsys)[0] == 0
    p = load_problem(path)
    with pytest.raises(ProblemError, match="assumes ideal sliding") as info:
        certified_region(p, "paper")
    doc = json.loads((tmp_path / "layer" / "certificate.json").read_text())
    assert [m["method"] for m in doc["methods"]] == list(METHODS)
    paper = doc["methods"][0]
    assert paper["applicable"] is False
    assert paper["reason"] == str(info.value).removeprefix(f"{path}: ")
    for m in doc["methods"][1:]:
        assert m["area"] == pytest.approx(certified_region(p, m["method"]).area)
    assert doc["parameters"]["certify"]["switching"] == "boundary_layer"
    page = parse_html(tmp_path / "layer" / "index.html")
    rows = page.table_with("method")[1:]
    assert rows[0][0] == "paper" and rows[0][1].startswith("not applicable: ")
    params = {r[0]: r[1] for r in page.table_with("parameter")[1:]}
    assert params["certify.switching"] == p.switching.describe()


@FRESH_GROUP
def test_a_fresh_report_records_the_installed_versions(fresh: Path) -> None:
    for problem in FRESH:
        assert _recorded_versions(folder(fresh, problem)) == dict(versions())


def test_validate_reaches_the_worker_processes(tmp_path: Path,
                                              monkeypatch: pytest.MonkeyPatch) -> None:
    """With workers, ``--validate`` is passed to every report's build (a pool that
    runs its tasks here, so that the simulation can be replaced)."""
    import concurrent.futures

    class HerePool:
        def __init__(self, **kwargs: Any) -> None:
            pass

        def __enter__(self) -> HerePool:
            return self

        def __exit__(self, *exc: Any) -> None:
            pass

        def map(self, fn: Any, *columns: Any) -> Any:
            return [fn(*args) for args in zip(*columns, strict=True)]

    validated: list[str] = []

    def simulated(problem: Any, regions: Any, **kwargs: Any) -> Any:
        validated.append(Path(problem.path).name)
        return unavailable("what the test's simulation said")

    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", HerePool)
    monkeypatch.setattr(facts_module, "validate", simulated)
    problems = [load_problem(ROOT / p) for p in ("problems/acc2004-table1-x-F0.toml",
                                                 "problems/acc2004-table1-y-F0.toml")]
    written = write_reports(problems, tmp_path, workers=2, simulate=True)
    assert validated == ["acc2004-table1-x-F0.toml", "acc2004-table1-y-F0.toml"]
    for folder_path, _ in written:
        doc = json.loads((folder_path / "certificate.json").read_text())
        assert doc["validation"]["reason"] == "what the test's simulation said"


def test_reports_built_in_parallel_are_the_same_files(tmp_path: Path) -> None:
    # the workers start afresh (forkserver): whole reports (no simulation), one-axis
    # ones (the cheapest)
    problems = [load_problem(ROOT / p) for p in ("problems/acc2004-table1-x-F0.toml",
                                                 "problems/acc2004-table1-y-F0.toml")]
    prov = provenance()
    one = write_reports(problems, tmp_path / "one", prov=prov, workers=1)
    two = write_reports(problems, tmp_path / "two", prov=prov, workers=2)
    assert [v for _, v in one] == [v for _, v in two]
    for (a, _), (b, _) in zip(one, two, strict=True):
        names = sorted(p.name for p in a.iterdir())
        assert names == sorted(p.name for p in b.iterdir()) and "index.html" in names
        for name in names:
            assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_a_figure_drawn_from_a_key_is_drawn_once_per_key_in_a_process(monkeypatch):
    from matplotlib.figure import Figure

    from certify.report.plots import output

    monkeypatch.setattr(output, "_shared_drawings", {})
    drawn = []

    def draw(label):
        def make():
            drawn.append(label)
            fig = Figure()
            fig.add_subplot().plot([0, 1], [0, len(label)])
            return fig
        return make

    first = output.draw_figures({"robot": draw("a")}, {"robot": ("layout", 1)})
    again = output.draw_figures({"robot": draw("b"), "region": draw("c")},
                                {"robot": ("layout", 1)})
    assert drawn == ["a", "c"] and again["robot"] == first["robot"]
    other = output.draw_figures({"robot": draw("dd")}, {"robot": ("layout", 2)})
    assert drawn == ["a", "c", "dd"] and other["robot"] != first["robot"]
    assert len(output._shared_drawings) == 2


def test_the_layout_key_holds_everything_the_layout_figure_draws(monkeypatch):
    # drawn afresh (nothing shared): equal keys give equal files, another start or
    # robot another key and another file, so sharing by key is never a stale figure
    from certify.report.plots import layout, output

    monkeypatch.setattr(output, "_shared_drawings", {})

    def fresh(problem):
        output._shared_drawings.clear()
        return output.draw_figures({"robot": lambda: layout.layout_plot(problem)})["robot"]

    x = load_problem(ROOT / "problems" / "acc2004-table1-x-F0.toml")
    z = load_problem(ROOT / "problems" / "acc2004-table1-z-F3.toml")
    assert layout.layout_key(x) == layout.layout_key(z) and fresh(x) == fresh(z)
    moved = with_overrides(x, {"motion.start": [0.05, 0.0, x.motion.start[2]]})
    other = load_problem(ROOT / "problems" / "illustrative-robocrane-3-3-xy-F3.toml")
    for problem in (moved, other):
        assert layout.layout_key(problem) != layout.layout_key(x)
        assert fresh(problem) != fresh(x)
