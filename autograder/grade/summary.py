"""The class at a glance, as plain data: what summary.html and summary.md show.

Statistics are over the students who handed in a file: rows with status
``no_submission`` (nothing to grade) or ``duplicate`` (a second file of the
same student) are listed, not averaged, since they would pull the class's
numbers toward an artefact of the hand-in rather than of the work.
"""

from __future__ import annotations

import statistics
from pathlib import Path

from autograder.judge.rubric import GROUPS
from autograder.sandbox.layers import warning_line

from .late import from_record
from .outputs import test_names

NOT_COUNTED = ("no_submission", "duplicate")
SLOWEST = 10


def class_summary(records: list[dict], out: Path | None = None) -> dict:
    """Everything the summary pages show, computed from the records.

    Parameters
    ----------
    records : list of dict
        The students' records (``grading.json``).
    out : Path, optional
        The output folder, to link each student to the page that exists.
    """
    counted = [r for r in records if r["status"] not in NOT_COUNTED]
    return {
        "students": len(records),
        "counted": len(counted),
        "max_total": max((r["max"] for r in records), default=0),
        "statuses": _status_counts(records),
        "total": _stats([r["total"] for r in counted]),
        "stubs": [_stub(group, counted) for group in GROUPS],
        "tests": [_test(name, counted) for name in test_names(records)],
        "misconceptions": misconceptions(counted),
        "slowest": slowest(records),
        "attention": attention(records),
        "late": late_rows(records),
        "rows": [_row(r, out) for r in sorted(records, key=lambda r: r["student"])],
        "sandbox_warning": sandbox_warning(records),
    }


def missing_layer_counts(records: list[dict]) -> dict[str, int]:
    """Each sandbox layer missing from some grading, with how many students lacked it."""
    counts: dict[str, int] = {}
    for record in records:
        for name in (record.get("sandbox") or {}).get("missing") or []:
            counts[name] = counts.get(name, 0) + 1
    return counts


def sandbox_warning(records: list[dict]) -> str | None:
    """The batch's one line about missing sandbox layers (None: all were in force)."""
    graded = sum(1 for r in records if (r.get("sandbox") or {}).get("in_force") is not None)
    return warning_line(missing_layer_counts(records), graded)


def _stats(values: list[float]) -> dict | None:
    if not values:
        return None
    return {"mean": statistics.fmean(values), "median": statistics.median(values),
            "min": min(values), "max": max(values)}


def _status_counts(records: list[dict]) -> list[tuple[str, int]]:
    counts: dict[str, int] = {}
    for record in records:
        counts[record["status"]] = counts.get(record["status"], 0) + 1
    return sorted(counts.items(), key=lambda item: (-item[1], item[0]))


def _stub(group: str, counted: list[dict]) -> dict:
    maxima = [sum(t["max_score"] for t in r["tests"] if t["stub"] == group) for r in counted]
    values = [r["subtotals"].get(group, 0.0) for r in counted]
    return {"name": group, "max": max(maxima, default=0), "stats": _stats(values)}


def _test(name: str, counted: list[dict]) -> dict:
    runs = [t for r in counted for t in r["tests"] if t["name"] == name]
    passed = sum(1 for t in runs if t["score"] >= t["max_score"])
    first = runs[0] if runs else {}
    return {"name": name, "stub": first.get("stub", name.split(".")[0]),
            "max": first.get("max_score", 0), "passed": passed, "runs": len(runs),
            "pass_rate": passed / len(runs) if runs else None,
            "mean": statistics.fmean(t["score"] for t in runs) if runs else None}


def misconceptions(records: list[dict]) -> list[dict]:
    """Each misconception the judge named, with the students and tests it was seen in."""
    seen: dict[str, dict] = {}
    for record in records:
        for test in record["tests"]:
            found = test.get("misconception")
            if not isinstance(found, dict) or not found.get("id"):
                continue
            entry = seen.setdefault(found["id"], {
                "id": found["id"], "title": found.get("title") or found["id"],
                "chapter": found.get("chapter"), "students": [], "tests": []})
            if record["student"] not in entry["students"]:
                entry["students"].append(record["student"])
            if test["name"] not in entry["tests"]:
                entry["tests"].append(test["name"])
    return sorted(seen.values(), key=lambda e: (-len(e["students"]), e["id"]))


def slowest(records: list[dict], count: int = SLOWEST) -> list[dict]:
    """The submissions that took longest to grade (timeouts and loops show up here)."""
    ranked = sorted(records, key=lambda r: (-r.get("seconds", 0.0), r["student"]))
    return [{"student": r["student"], "seconds": r.get("seconds", 0.0), "status": r["status"]}
            for r in ranked[:count]]


def attention(records: list[dict]) -> list[dict]:
    """Rows an instructor should look at: not graded normally, or with a note."""
    rows = []
    for record in sorted(records, key=lambda r: r["student"]):
        if record["status"] != "ok" or record.get("note"):
            rows.append({"student": record["student"], "status": record["status"],
                         "message": record["message"], "note": record.get("note"),
                         "origin": record.get("origin")})
    return rows


def late_rows(records: list[dict]) -> list[dict]:
    """The late submissions, how late (when known) and what says so, latest first."""
    rows = []
    for record in records:
        late = from_record(record.get("late"))
        if late is not None:
            rows.append({"student": record["student"], "how": late.describe(),
                         "seconds": late.seconds, "evidence": late.evidence})
    return sorted(rows, key=lambda r: (-(r["seconds"] or 0.0), r["student"]))


def _row(record: dict, out: Path | None) -> dict:
    late = from_record(record.get("late"))
    return {"student": record["student"], "total": record["total"], "max": record["max"],
            "subtotals": [record["subtotals"].get(g, 0.0) for g in GROUPS],
            "status": record["status"], "seconds": record.get("seconds", 0.0),
            "late": late.describe() if late else "",
            "link": _link(record["student"], out)}


def _link(student: str, out: Path | None) -> str:
    """The student's feedback page, or their results.json until that page exists."""
    if out is not None and not (out / student / "feedback.html").is_file():
        return f"{student}/results.json"
    return f"{student}/feedback.html"
