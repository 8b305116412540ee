"""Tests of ``certify check`` outputs for CI (``--json``, ``--junit``, ``--summary``),
of baselines (``certify baseline``, ``--baseline``, ``--tolerance``), and of every
error message and exit code they add.

The written JSON, XML and Markdown are parsed and their values compared with
values recomputed here through the query API (areas, margins, scales) and by
hand (relative drops).
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest
from factories import out_of_range

from certify.baseline import NOISE, compare_metric, load_baseline, parse_baseline
from certify.check import DesignCheck, ProblemCheck, RequirementResult, check_problem
from certify.cli import main
from certify.metrics import Metric, design_metrics, task_answers
from certify.problem import load_problem
from certify.queries import margin, max_disturbance, max_eta
from certify.report.junit import junit_xml
from certify.shapes import Box
from certify.vocabulary import Status
from certify.workspace import certified_set as certified_region

ROOT = Path(__file__).resolve().parents[2]
F0 = ROOT / "problems" / "acc2004-table1-xy-F0.toml"
F3 = ROOT / "problems" / "acc2004-table1-xy-F3.toml"


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def variant(write_toml: Any, name: str, **replace: str) -> Path:
    """The F3 problem file with text replacements (old=new pairs by keyword)."""
    text = F3.read_text(encoding="utf-8")
    for old, new in replace.values():
        assert old in text
        text = text.replace(old, new)
    return write_toml(text, name)


def failing_problem(write_toml: Any) -> Path:
    return variant(write_toml, "failing.toml",
                   r=("min_tension = 0.0", "min_tension = 100.0"))


# --------------------------------------------------------------------------- --json


def test_task_answers_of_another_set_are_refused() -> None:
    """The metrics and the check reuse task answers only for the set they answer."""
    p = load_problem(F3)
    region, other = certified_region(p), certified_region(p, "tight")
    known = task_answers(region, p.requirements.region)
    with pytest.raises(ValueError, match="about another set or requirement region"):
        design_metrics(other, known)
    with pytest.raises(ValueError, match="about another set or requirement region"):
        check_problem(p.with_method("tight"), other, known)
    elsewhere = Box(((0.0, 0.01), (0.0, 0.01)))
    with pytest.raises(ValueError, match="about another set or requirement region"):
        known.of(region, elsewhere)



def test_json_holds_recomputed_values(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                      ) -> None:
    out = tmp_path / "check.json"
    code, stdout, _ = run(["check", F0, F3, "--json", out], capsys)
    assert code == 0
    assert stdout.splitlines()[0].split() == ["problem", "method", "requirement", "required",
                                              "certified", "margin", "result"]
    doc = json.loads(out.read_text())
    assert doc["schema_version"] == 1 and doc["kind"] == "certify-check"
    assert doc["result"] == "pass" and doc["exit_code"] == 0
    assert doc["counts"] == {"problems": 2, "requirements": 6, "requirements_failed": 0,
                             "requirements_inconclusive": 0, "regressions": 0}
    for entry, path in zip(doc["problems"], (F0, F3), strict=True):
        p = load_problem(path)
        region = certified_region(p)
        task = p.requirements.region
        assert entry["problem"]["sha256"] == p.sha256
        reqs = {r["name"]: r for r in entry["requirements"]}
        assert reqs["min_tension"]["certified"] == pytest.approx(margin(region, task).min_tension)
        assert reqs["disturbance_scale"]["certified"] == pytest.approx(
            max_disturbance(region, task).scale)
        m = entry["metrics"]
        assert m["area"]["value"] == pytest.approx(region.area)
        assert m["reaching_rate"]["value"] == pytest.approx(max_eta(region, task).eta)
        assert entry["baseline"] is None


def test_outputs_are_written_when_the_check_fails(write_toml: Any, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    bad = failing_problem(write_toml)
    j, x, s = tmp_path / "c.json", tmp_path / "deep" / "c.xml", tmp_path / "s.md"
    code, stdout, _ = run(["check", bad, F0, "--json", j, "--junit", x, "--summary", s],
                          capsys)
    assert code == 1
    assert "FAIL" in stdout
    doc = json.loads(j.read_text())
    assert doc["result"] == "fail" and doc["exit_code"] == 1
    assert doc["counts"]["requirements_failed"] == 1
    assert x.exists() and s.exists()


# --------------------------------------------------------------------------- --junit


def test_junit_has_one_case_per_requirement_with_values(write_toml: Any, tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    bad = failing_problem(write_toml)
    out = tmp_path / "junit.xml"
    assert run(["check", bad, F0, "--junit", out], capsys)[0] == 1
    root = ET.parse(out).getroot()
    assert root.tag == "testsuites"
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("6", "1", "0")
    suites = root.findall("testsuite")
    assert [s.get("name") for s in suites] == [str(bad), str(F0)]
    for suite in suites:
        cases = suite.findall("testcase")
        assert [c.get("name") for c in cases] == ["region", "min_tension", "disturbance_scale"]
    (failure,) = root.iter("failure")
    p = load_problem(bad)
    certified = margin(certified_region(p), p.requirements.region).min_tension
    message = failure.get("message") or ""
    assert "required >= 100 N" in message
    got = float(re.search(r"certified (-?[\d.e+-]+) N", message).group(1))  # type: ignore[union-attr]
    assert got == pytest.approx(certified, rel=1e-5)
    margin_shown = float(re.search(r"margin ([+-][\d.e+-]+) N", message).group(1))  # type: ignore[union-attr]
    assert margin_shown == pytest.approx(certified - 100.0, rel=1e-5)
    assert failure.get("type") == "requirement not met"


def test_junit_marks_inconclusive_as_error_and_no_requirements_as_skipped() -> None:
    p = load_problem(F3)
    unsure = RequirementResult("reaching_rate", 0.1, None, None, Status.INCONCLUSIVE,
                               "m/s^2", "largest eta on every axis")
    results = [DesignCheck(ProblemCheck(p, "paper", (unsure,)), ()),
               DesignCheck(ProblemCheck(p, "paper", ()), ())]
    root = ET.fromstring(junit_xml(results))
    assert (root.get("tests"), root.get("errors"), root.get("skipped")) == ("2", "1", "1")
    (error,) = root.iter("error")
    assert error.get("message") == ("reaching_rate: required >= 0.1 m/s^2, certified: "
                                    "inconclusive (a solver failed or was inaccurate; nothing "
                                    "is claimed); largest eta on every axis")
    (skipped,) = root.iter("skipped")
    assert skipped.get("message") == "the problem file states no requirements"


def test_inconclusive_check_exits_3(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    def unsure(problem: Any, baseline: Any = None, tolerance: float = 0.0,
               with_metrics: bool = True) -> DesignCheck:
        r = RequirementResult("area", 0.01, None, None, Status.INCONCLUSIVE, "m^2", "")
        return DesignCheck(ProblemCheck(problem, problem.method, (r,)), ())

    monkeypatch.setattr("certify.cli.check.design_check", unsure)
    out = tmp_path / "c.json"
    code, stdout, _ = run(["check", F3, "--json", out], capsys)
    assert code == 3 and "INCONCLUSIVE" in stdout
    assert json.loads(out.read_text())["exit_code"] == 3


# --------------------------------------------------------------------------- --summary


def summary_rows(text: str) -> list[list[str]]:
    return [[re.sub(r"\\(.)", r"\1", c.strip()) for c in re.split(r"(?<!\\)\|", line)[1:-1]]
            for line in text.splitlines() if line.startswith("| ")]


def test_summary_markdown(write_toml: Any, tmp_path: Path,
                          capsys: pytest.CaptureFixture[str]) -> None:
    bad = failing_problem(write_toml)
    out = tmp_path / "summary.md"
    assert run(["check", bad, F0, "--summary", out], capsys)[0] == 1
    text = out.read_text(encoding="utf-8")
    assert text.splitlines()[0] == "## certify check: ❌ FAIL"
    assert "2 problem file(s), 6 requirement(s): 5 pass, 1 fail, 0 inconclusive." in text
    rows = summary_rows(text)
    header, body = rows[0], rows[1:]
    assert header == ["problem", "method", "requirement", "required", "certified", "margin",
                      "result"]
    assert len(body) == 6
    failing = [r for r in body if r[-1] == "❌ FAIL"]
    assert [(r[0], r[2], r[3]) for r in failing] == [(str(bad), "min_tension", "100")]
    p = load_problem(bad)
    certified = margin(certified_region(p), p.requirements.region).min_tension
    assert float(failing[0][4]) == pytest.approx(certified, rel=1e-5)


# --------------------------------------------------------------------------- baselines


@pytest.fixture
def base(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> Path:
    out = tmp_path / "baseline.json"
    code, stdout, _ = run(["baseline", F0, F3, "-o", out], capsys)
    assert code == 0 and stdout.splitlines()[-1] == f"wrote {out}"
    return out


def test_baseline_file_holds_recomputed_metrics(base: Path) -> None:
    doc = json.loads(base.read_text())
    assert doc["schema_version"] == 1 and doc["kind"] == "certify-baseline"
    assert "date" not in doc
    for entry, path in zip(doc["certificates"], (F0, F3), strict=True):
        p = load_problem(path)
        region = certified_region(p)
        task = p.requirements.region
        m = entry["metrics"]
        assert entry["problem"]["sha256"] == p.sha256 and entry["method"] == "paper"
        assert m["area"]["value"] == pytest.approx(region.area)
        assert m["disturbance_scale"]["value"] == pytest.approx(
            max_disturbance(region, task).scale)
        assert m["reaching_rate"]["value"] == pytest.approx(max_eta(region, task).eta)
        assert m["tension_margin"]["value"] == pytest.approx(margin(region, task).min_tension)


def test_baseline_is_reproducible(base: Path, tmp_path: Path,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    again = tmp_path / "again.json"
    assert run(["baseline", F0, F3, "-o", again], capsys)[0] == 0
    assert again.read_bytes() == base.read_bytes()


def test_unchanged_design_passes_its_baseline(base: Path, capsys: pytest.CaptureFixture[str]
                                              ) -> None:
    code, out, _ = run(["check", F0, F3, "--baseline", base], capsys)
    assert code == 0
    assert out.count(": ok: ") == 8


def test_drop_beyond_tolerance_fails_and_says_which_and_how_much(
        base: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    # The same file, now with 4 N disturbances: the certified area shrinks.
    text = F3.read_text().replace("force = [3.0, 3.0, 0.0]", "force = [4.0, 4.0, 0.0]")
    changed = tmp_path / "problems" / F3.name
    changed.parent.mkdir()
    changed.write_text(text)
    old_area = certified_region(load_problem(F3)).area
    new_area = certified_region(load_problem(changed)).area
    drop = (old_area - new_area) / old_area                  # by hand
    assert 0.05 < drop < 0.9
    json_out, junit_out = tmp_path / "c.json", tmp_path / "c.xml"
    # Matched by name (the path differs from the baseline's).
    code, out, _ = run(["check", changed, "--baseline", base, "--tolerance", "0.05",
                        "--json", json_out, "--junit", junit_out], capsys)
    assert code == 1
    line = next(x for x in out.splitlines() if "certified area" in x)
    assert ": FAIL: certified area dropped by" in line
    pct = float(re.search(r"\(([\d.]+)%\), more than the tolerance 0.05 \(5%\)", line).group(1))  # type: ignore[union-attr]
    assert pct == pytest.approx(100 * drop, rel=1e-3)
    doc = json.loads(json_out.read_text())
    comps = {c["metric"]: c for c in doc["problems"][0]["baseline"]["comparisons"]}
    assert comps["area"]["result"] == "fail"
    assert comps["area"]["relative_change"] == pytest.approx(-drop, rel=1e-9)
    assert comps["area"]["baseline"] == pytest.approx(old_area)
    assert comps["area"]["current"] == pytest.approx(new_area)
    assert doc["counts"]["regressions"] >= 1
    root = ET.parse(junit_out).getroot()
    names = [c.get("name") for c in root.iter("testcase")]
    assert names[-4:] == ["baseline.area", "baseline.disturbance_scale",
                          "baseline.reaching_rate", "baseline.tension_margin"]
    failed = {c.get("name") for c in root.iter("testcase") if c.find("failure") is not None}
    assert "baseline.area" in failed
    # A tolerance above the drop passes.
    code, _, _ = run(["check", changed, "--baseline", base, "--tolerance", "0.95"], capsys)
    assert code == 0


def test_certificate_json_serves_as_baseline(capsys: pytest.CaptureFixture[str],
                                             monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    cert = "reports/acc2004-table1-xy-F3/certificate.json"
    code, out, _ = run(["check", "problems/acc2004-table1-xy-F3.toml", "--baseline", cert],
                       capsys)
    assert code == 0 and out.count(": ok: ") == 4


def test_check_json_serves_as_baseline(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                       ) -> None:
    out = tmp_path / "c.json"
    assert run(["check", F3, "--json", out], capsys)[0] == 0
    assert run(["check", F3, "--baseline", out], capsys)[0] == 0


def test_problem_missing_from_baseline_is_noted_not_failed(
        write_toml: Any, base: Path, capsys: pytest.CaptureFixture[str]) -> None:
    other = variant(write_toml, "new.toml", n=('name = "ACC 2004 Table I, x-y motion, Fx = Fy '
                                               '= 3 N"', 'name = "a new design"'))
    code, out, _ = run(["check", other, "--baseline", base], capsys)
    assert code == 0
    assert f"  {other}: no entry for this problem in {base}: not compared" in out


def metric(name: str, value: float | None, status: str = "certified") -> Metric:
    return Metric(name, value, status)


@pytest.mark.parametrize(("old", "new", "tol", "verdict"), [
    (metric("area", 1.0), metric("area", 0.9), 0.1, Status.CERTIFIED),
    (metric("area", 1.0), metric("area", 0.9 - 1e-6), 0.1, Status.NOT_CERTIFIED),
    (metric("area", 1.0), metric("area", 1.0 - NOISE / 2), 0.0, Status.CERTIFIED),
    (metric("area", 1.0), metric("area", 2.0), 0.0, Status.CERTIFIED),
    (metric("tension_margin", 0.0), metric("tension_margin", -1e-3), 0.5, Status.NOT_CERTIFIED),
    (metric("tension_margin", -2.0), metric("tension_margin", -2.5), 0.2, Status.NOT_CERTIFIED),
    (metric("tension_margin", -2.0), metric("tension_margin", -2.3), 0.2, Status.CERTIFIED),
    (metric("reaching_rate", None, "unbounded"), metric("reaching_rate", 5.0), 0.5,
     Status.NOT_CERTIFIED),
    (metric("reaching_rate", 5.0), metric("reaching_rate", None, "unbounded"), 0.0,
     Status.CERTIFIED),
    (metric("reaching_rate", 5.0), metric("reaching_rate", None, "not_certified"), 0.0,
     Status.NOT_CERTIFIED),
    (metric("reaching_rate", 5.0), metric("reaching_rate", None, "inconclusive"), 0.0,
     Status.INCONCLUSIVE),
    (metric("reaching_rate", None, "not_applicable"), metric("reaching_rate", 1.0), 0.0,
     Status.CERTIFIED),
])
def test_compare_metric_rules(old: Metric, new: Metric, tol: float, verdict: Status) -> None:
    assert compare_metric(old, new, tol).status is verdict


def test_compare_message_states_which_and_how_much() -> None:
    c = compare_metric(metric("disturbance_scale", 4.0), metric("disturbance_scale", 3.0), 0.1)
    assert c.message == ("max disturbance scale dropped by 1 (25%), more than the tolerance "
                         "0.1 (10%): 4 -> 3")
    assert c.change == pytest.approx(-1.0) and c.relative_change == pytest.approx(-0.25)


# --------------------------------------------------------------------------- errors


def test_baseline_errors_exit_2_and_write_nothing(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    cases = {
        "missing.json": (None, "no such file"),
        "notjson.json": ("{", "is not valid JSON (Expecting property name enclosed in double "
                              "quotes: line 1 column 2 (char 1))"),
        "array.json": ("[]", "the document must be a JSON object, got list"),
        "nover.json": ("{}", "schema_version is missing; expected a certify certificate.json, "
                             "baseline or check --json file"),
        "v2.json": ('{"schema_version": 2}', "schema_version must be 1, got 2"),
        "kind.json": ('{"schema_version": 1, "kind": "x"}',
                      "kind must be one of certify-certificate, certify-baseline, "
                      "certify-check, got 'x'"),
        "nolist.json": ('{"schema_version": 1, "kind": "certify-baseline"}',
                        "certificates is missing"),
        "value.json": (json.dumps({"schema_version": 1, "kind": "certify-baseline",
                                   "certificates": [{
                                       "problem": {"name": "n", "file": "f", "sha256": ""},
                                       "method": "paper",
                                       "metrics": {"area": {"value": "big",
                                                            "status": "certified"}}}]}),
                       "certificates[0].metrics.area.value must be a finite number or null, "
                       "got 'big'"),
    }
    for name, (content, message) in cases.items():
        path = tmp_path / name
        if content is not None:
            path.write_text(content)
        out = tmp_path / f"{name}.out.json"
        code, stdout, err = run(["check", F3, "--baseline", path, "--json", out], capsys)
        assert (code, stdout) == (2, ""), name
        assert err == f"error: {path}: {message}\n", name
        assert not out.exists()


def test_baseline_directory_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(["check", F3, "--baseline", tmp_path], capsys)
    assert (code, out) == (2, "")
    assert err == f"error: {tmp_path}: is a directory, expected a baseline JSON file\n"


@pytest.mark.parametrize(("value", "message"), [
    ("-0.1", "--tolerance must be a finite number >= 0, got '-0.1'"),
    ("nan", "--tolerance must be a finite number >= 0, got 'nan'"),
    ("inf", "--tolerance must be a finite number >= 0, got 'inf'"),
    ("5%", "--tolerance must be a number >= 0 (relative, e.g. 0.01 for 1%), got '5%'"),
])
def test_bad_tolerance_exits_2(base: Path, value: str, message: str,
                               capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(["check", F3, "--baseline", base, "--tolerance", value], capsys)
    assert (code, out, err) == (2, "", f"error: {message}\n")


def test_tolerance_without_baseline_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(["check", F3, "--tolerance", "0.1"], capsys)
    assert (code, out, err) == (2, "", "error: --tolerance needs --baseline FILE\n")


def test_output_paths_are_checked_before_anything(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(["check", F3, "--json", tmp_path], capsys)
    assert (code, out) == (2, "")
    assert err == f"error: --json {tmp_path}: is a folder, expected a file name\n"
    same = tmp_path / "x"
    code, out, err = run(["check", F3, "--json", same, "--summary", same], capsys)
    assert (code, out) == (2, "")
    assert err == f"error: --json and --summary name the same file {same}\n"
    assert not same.exists()
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    code, out, err = run(["check", F3, "--junit", blocker / "j.xml"], capsys)
    assert (code, out) == (2, "")
    assert err == f"error: --junit {blocker / 'j.xml'}: {blocker} is a file, expected a folder\n"


def test_bad_problem_exits_2_before_outputs(write_toml: Any, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    bad = variant(write_toml, "bad.toml", m=("mass = 11.68", "mass = 0"))
    out = tmp_path / "c.json"
    code, stdout, err = run(["check", F3, bad, "--json", out], capsys)
    assert (code, stdout) == (2, "")
    assert err == f"error: {bad}: {out_of_range('robot.mass', '0')}\n"
    assert not out.exists()


def test_baseline_command_errors(tmp_path: Path, write_toml: Any,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(["baseline", F3, "-o", tmp_path], capsys)
    assert (code, out) == (2, "")
    assert err == f"error: -o {tmp_path}: is a folder, expected a file name\n"
    bad = variant(write_toml, "bad.toml", m=("mass = 11.68", "mass = 0"))
    target = tmp_path / "b.json"
    code, out, err = run(["baseline", F3, bad, "-o", target], capsys)
    assert (code, out) == (2, "")
    assert err == f"error: {bad}: {out_of_range('robot.mass', '0')}\n"
    assert not target.exists()
    code, out, err = run(["baseline", F3], capsys)
    assert code == 2 and out == ""
    assert err.splitlines() == ["error: certify baseline: the following arguments are "
                                "required: -o/--output (see certify baseline --help)"]


def test_parse_baseline_accepts_what_baseline_writes(base: Path) -> None:
    loaded = load_baseline(base)
    again = parse_baseline(json.loads(base.read_text()), str(base))
    assert loaded == again
    assert [e.name for e in loaded.entries] == [load_problem(F0).name, load_problem(F3).name]


def test_the_table_alone_computes_no_metric(monkeypatch: pytest.MonkeyPatch,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    # the headline metrics (max-eta's search among them) only feed --json and --baseline
    import certify.check as check_module

    def no_metrics(region: Any) -> Any:
        raise AssertionError("metrics computed for the table alone")

    monkeypatch.setattr(check_module, "design_metrics", no_metrics)
    code, stdout, _ = run(["check", F3], capsys)
    assert code == 0 and "region" in stdout
