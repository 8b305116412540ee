"""``certify check --junit``: JUnit XML, the format CI dashboards read.

One ``<testsuite>`` per problem file and one ``<testcase>`` per requirement
(``name`` the requirement, ``classname`` ``certify.<file stem>``); a failed
requirement carries ``<failure>`` whose message states the required and the
certified value, an inconclusive one ``<error>``.  With a baseline, each
metric compared adds a test case ``baseline.<metric>``.  No timings are
written, so the file depends on the inputs only.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

from certify.baseline import result_word
from certify.check import DesignCheck
from certify.vocabulary import Status

#: Characters XML 1.0 does not allow (C0 controls but tab, newline and carriage
#: return; lone surrogates; U+FFFE, U+FFFF).
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def xml_text(text: str) -> str:
    """``text`` with every character XML 1.0 cannot hold written as ``\\xNN``
    (``\\uNNNN``), so that the document stays well-formed whatever a file name holds."""
    return _NOT_XML.sub(lambda m: f"\\x{ord(m.group()):02x}" if ord(m.group()) < 0x100
                        else f"\\u{ord(m.group()):04x}", text)


def _element(parent: ET.Element, tag: str, attrs: dict[str, str]) -> ET.Element:
    return ET.SubElement(parent, tag, {k: xml_text(v) for k, v in attrs.items()})


def _case(suite: ET.Element, classname: str, name: str, file: str, status: Status,
          message: str, kind: str) -> str:
    case = _element(suite, "testcase", {"classname": classname, "name": name, "file": file})
    word = result_word(status)
    if word == "fail":
        _element(case, "failure", {"message": message, "type": kind}).text = xml_text(message)
    elif word == "inconclusive":
        _element(case, "error", {"message": message, "type": "inconclusive"}).text = xml_text(
            message)
    else:
        ET.SubElement(case, "system-out").text = xml_text(message)
    return word


def junit_xml(results: Sequence[DesignCheck]) -> bytes:
    """The JUnit XML document of a design check."""
    root = ET.Element("testsuites", {"name": "certify check"})
    totals = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
    for result in results:
        problem = result.problem
        suite = _element(root, "testsuite", {"name": problem.path})
        props = ET.SubElement(suite, "properties")
        for key, value in (("problem", problem.name), ("method", result.check.method),
                           ("sha256", problem.sha256)):
            _element(props, "property", {"name": key, "value": value})
        classname = "certify." + Path(problem.path).stem.replace(".", "_")
        counts = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
        words = []
        for r in result.check.results:
            words.append(_case(suite, classname, r.name, problem.path, r.status, r.message,
                               "requirement not met"))
        for c in result.comparisons or ():
            words.append(_case(suite, classname, f"baseline.{c.metric}", problem.path,
                               c.status, c.message, "baseline regression"))
        skipped = []
        if not result.check.results:
            skipped.append(("requirements", "the problem file states no requirements"))
        if result.baseline_note:
            skipped.append(("baseline", result.baseline_note))
        for name, note in skipped:
            case = _element(suite, "testcase", {"classname": classname, "name": name,
                                                "file": problem.path})
            _element(case, "skipped", {"message": note})
        counts["tests"] = len(words) + len(skipped)
        counts["failures"] = words.count("fail")
        counts["errors"] = words.count("inconclusive")
        counts["skipped"] = len(skipped)
        for key, value in counts.items():
            suite.set(key, str(value))
            totals[key] += value
    for key, value in totals.items():
        root.set(key, str(value))
    ET.indent(root)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True) + b"\n"
