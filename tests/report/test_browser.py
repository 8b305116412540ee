"""The committed HTML reports in a real headless browser (Chromium).

For each report: the page loads, every image renders (non-zero natural size),
and nothing is logged to the console.  A copy of the page gets a small probe
script at the top of ``<head>`` that records errors and console calls and,
on load, writes its findings into the DOM, which ``--dump-dom`` prints.  The
unmodified page is also loaded with console logging on stderr, which must
show no console message at all (the page has no scripts).  A screenshot of
each page is kept under ``test-artifacts/``.

``.ci/run`` installs Chromium (``apt-get install -y chromium``) when it is
absent; elsewhere the test is skipped if there is no Chromium.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from factories import slow_after

ROOT = Path(__file__).resolve().parents[2]
ARTIFACTS = ROOT / "test-artifacts"
REPORTS = sorted((ROOT / "reports").glob("*/index.html"))
CHROMIUM = next((c for c in ("/usr/bin/chromium", shutil.which("chromium"),
                             shutil.which("chromium-browser")) if c and Path(c).exists()), None)
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars")

pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="Chromium is not installed (.ci/run installs it with "
                             "apt-get install -y chromium)")

PROBE = """<script>
(function () {
  var errors = [];
  window.addEventListener("error", function (e) {
    var t = e.target;
    errors.push(t && t.tagName ? "failed to load " + t.tagName : String(e.message));
  }, true);
  ["error", "warn", "log", "info"].forEach(function (level) {
    console[level] = function () {
      errors.push("console." + level + ": " + Array.prototype.join.call(arguments, " "));
    };
  });
  window.addEventListener("load", function () {
    var images = Array.prototype.slice.call(document.images);
    var result = {
      title: document.title,
      images: images.length,
      broken: images.filter(function (i) { return !(i.complete && i.naturalWidth > 0 &&
                                                    i.naturalHeight > 0); })
                    .map(function (i) { return i.alt; }),
      sizes: images.map(function (i) { return [i.naturalWidth, i.naturalHeight]; }),
      errors: errors
    };
    var pre = document.createElement("pre");
    pre.id = "probe-result";
    pre.textContent = JSON.stringify(result);
    document.body.appendChild(pre);
  });
})();
</script>"""


def chromium(tmp_path: Path, *args: str) -> subprocess.CompletedProcess[str]:
    profile = tmp_path / f"profile-{len(list(tmp_path.glob('profile-*')))}"
    return subprocess.run([str(CHROMIUM), *FLAGS, f"--user-data-dir={profile}", *args],
                          capture_output=True, text=True, timeout=120, check=False)


def probe(html: str, tmp_path: Path) -> dict:
    """Load ``html`` with the probe; return what it found on load."""
    probed = tmp_path / "probed.html"
    probed.write_text(html.replace('<meta charset="utf-8">',
                                   '<meta charset="utf-8">\n' + PROBE, 1), encoding="utf-8")
    done = chromium(tmp_path, "--virtual-time-budget=10000", "--dump-dom", probed.as_uri())
    match = re.search(r'<pre id="probe-result">(.*?)</pre>', done.stdout, re.S)
    assert match, f"the page did not load:\n{done.stderr[-2000:]}"
    return json.loads(match.group(1).replace("&lt;", "<").replace("&gt;", ">")
                      .replace("&quot;", '"').replace("&amp;", "&"))


def console_lines(page: Path, tmp_path: Path, *args: str) -> list[str]:
    """Console messages Chromium logs on stderr while loading the unmodified ``page``."""
    # Headless Chromium exits after a screenshot or a DOM dump; ask for one of them.
    action = () if any(a.startswith("--screenshot") for a in args) else ("--dump-dom",)
    plain = chromium(tmp_path, "--enable-logging=stderr", "--v=0", *action, *args,
                     page.as_uri())
    return [line for line in plain.stderr.splitlines() if ":CONSOLE" in line]


def test_probe_sees_broken_images_and_console_output(tmp_path: Path) -> None:
    """The harness itself: a page with a missing image and console output is caught."""
    bad = ('<!DOCTYPE html><html><head><meta charset="utf-8"><title>bad</title></head>'
           '<body><img src="missing.png" alt="gone"><script>console.error("boom")</script>'
           "</body></html>")
    result = probe(bad, tmp_path)
    assert result["broken"] == ["gone"]
    assert "console.error: boom" in result["errors"]
    page = tmp_path / "bad.html"
    page.write_text(bad)
    assert any("boom" in line for line in console_lines(page, tmp_path))


@pytest.mark.skipif(not REPORTS, reason="no committed reports under reports/")
@pytest.mark.parametrize("page", slow_after(3, REPORTS, one_argument=True),
                         ids=[p.parent.name for p in REPORTS])
def test_report_renders_in_chromium(page: Path, tmp_path: Path) -> None:
    html = page.read_text(encoding="utf-8")
    assert "<script" not in html
    result = probe(html, tmp_path)
    assert result["title"].startswith("Certification report: ")
    # Every figure of the report folder, and nothing else (3 to 5 by motion kind).
    assert result["images"] == len(list(page.parent.glob("*.svg"))) >= 3
    assert result["broken"] == []
    assert all(w > 0 and h > 0 for w, h in result["sizes"])
    assert result["errors"] == []

    ARTIFACTS.mkdir(exist_ok=True)
    shot = ARTIFACTS / f"report-{page.parent.name}.png"
    shot.unlink(missing_ok=True)
    assert console_lines(page, tmp_path, "--window-size=1280,4000",
                         f"--screenshot={shot}") == []
    assert shot.exists() and shot.stat().st_size > 10_000
