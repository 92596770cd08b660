"""``astar-kit export canvas|moodle``: grades.csv into an LMS gradebook import file.

Every test that writes an import file reads it back with the csv module and
checks each student's cell against grades.csv (read by the kit's own
reader), so a score can never drift between the two files.
"""

from __future__ import annotations

import csv
import subprocess
import sys
from decimal import Decimal
from pathlib import Path

import pytest

from autograder.cli import main
from autograder.export.canvas import CANVAS
from autograder.export.gradebook import format_score
from autograder.grade.outputs import GRADES, grades_csv, read_grades
from autograder.record import GradingRecord

LMS = Path(__file__).parent / "lms"
CANVAS_ONE = LMS / "canvas_gradebook.csv"
CANVAS_TWO = LMS / "canvas_gradebook_two.csv"
MOODLE_FILE = LMS / "moodle_grades.csv"
HW2 = "HW2 A* (12345)"
HW1 = "HW1 Dijkstra (12344)"
MOODLE_HW2 = "Assignment: HW2 A* (Real)"


def record(student: str, total: float, status: str = "ok",
           maximum: float = 100) -> GradingRecord:
    """A record with what grades_csv reads; the subtotals are not exported."""
    return GradingRecord(student, total=total, max_total=maximum, status=status,
                         subtotals={"solve": total})


# Canvas logins; BJones is "bjones" here, as a folder name would have it.
CANVAS_CLASS = [record("asmith", 100), record("bjones", 83.5), record("cwu", 40, "crashed"),
                record("dlee", 0, "no_submission")]
MOODLE_CLASS = [record("asmith@example.edu", 97), record("b.jones@example.edu", 61.25),
                record("cwu@example.edu", 12, "syntax_error"),
                record("dlee@example.edu", 0, "no_submission")]


def graded(tmp_path: Path, records: list[dict], name: str = "report") -> Path:
    """An OUT_DIR holding the grades.csv the kit writes for ``records``."""
    out = tmp_path / name
    out.mkdir()
    (out / GRADES).write_text(grades_csv(records))
    return out


def export(lms: str, out: Path, gradebook: Path, target: Path, *extra: str) -> int:
    return main(["export", lms, str(out), "--gradebook", str(gradebook), "--out", str(target),
                 *extra])


def read_csv(path: Path) -> list[list[str]]:
    with open(path, newline="", encoding="utf-8-sig") as handle:
        return list(csv.reader(handle))


def cells(path: Path, key: str, column: str) -> dict[str, str]:
    """``column``'s cell of each row, by the row's ``key`` cell."""
    header, *rows = read_csv(path)
    return {row[header.index(key)]: row[header.index(column)] for row in rows}


def assert_scores_match(path: Path, out: Path, key_of, column: str, blank: str,
                        zero_missing: bool = False) -> int:
    """Check every student row of ``path`` against grades.csv; return rows checked.

    ``key_of(row)`` gives a row's grades.csv student id (normalized as the
    export compares them), or None for a row that is not a student.
    """
    grades = {row["student"].casefold(): row for row in read_grades(out / GRADES)}
    header, *rows = read_csv(path)
    checked = 0
    for row in rows:
        key = key_of(dict(zip(header, row, strict=True)))
        if key is None:
            continue
        cell = row[header.index(column)]
        grade = grades.get(key)
        if grade is None or grade["status"] == "no_submission":
            assert cell == ("0" if zero_missing else blank), (key, cell)
        else:
            assert Decimal(cell) == Decimal(grade["total"]), (key, cell, grade["total"])
        checked += 1
    assert checked, "no student row was checked"
    return checked


def canvas_login(row: dict) -> str | None:
    if not row["ID"] or row["Student"] == "Student, Test":
        return None
    return row["SIS Login ID"].casefold()


def moodle_email(row: dict) -> str:
    return row["Email address"].casefold()


def assert_only_column_changed(before: Path, after: Path, column: str) -> None:
    """Every cell but ``column``'s in a student row is as the export had it."""
    old, new = read_csv(before), read_csv(after)
    assert new[0] == old[0] and len(new) == len(old)
    index = old[0].index(column)
    for old_row, new_row in zip(old, new, strict=True):
        assert old_row[:index] + old_row[index + 1:] == new_row[:index] + new_row[index + 1:]


# --- Canvas -----------------------------------------------------------------

def test_canvas_fills_the_only_assignment_column(tmp_path, capsys):
    out, target = graded(tmp_path, CANVAS_CLASS), tmp_path / "import.csv"
    assert export("canvas", out, CANVAS_ONE, target) == 0
    assert assert_scores_match(target, out, canvas_login, HW2, blank="") == 5
    assert_only_column_changed(CANVAS_ONE, target, HW2)
    raw = target.read_bytes()
    assert raw.startswith(b"\xef\xbb\xbf") and b"\r\n" not in raw  # as the export was
    assert raw.splitlines()[1] == CANVAS_ONE.read_bytes().splitlines()[1]  # Points Possible
    scores = cells(target, "SIS Login ID", HW2)
    assert scores["asmith"] == "100" and scores["BJones"] == "83.5"  # no float noise
    assert "(3 scores from grades.csv, 2 no grade)" in capsys.readouterr().out


def test_canvas_students_without_a_grade_stay_blank(tmp_path):
    out, target = graded(tmp_path, CANVAS_CLASS), tmp_path / "import.csv"
    assert export("canvas", out, CANVAS_ONE, target) == 0
    scores = cells(target, "Student", HW2)
    # dlee is no_submission, ppatel has no row in grades.csv, the Test Student is left alone
    assert scores["Lee, Dan"] == scores["Patel, Priya"] == scores["Student, Test"] == ""
    assert scores["Wu, Carol"] == "40"  # a crashed file is graded: its score counts


def test_missing_as_zero_gives_0_to_students_only(tmp_path):
    out, target = graded(tmp_path, CANVAS_CLASS), tmp_path / "import.csv"
    assert export("canvas", out, CANVAS_ONE, target, "--missing-as-zero") == 0
    assert_scores_match(target, out, canvas_login, HW2, blank="", zero_missing=True)
    scores = cells(target, "Student", HW2)
    assert scores["Lee, Dan"] == scores["Patel, Priya"] == "0"
    assert scores["Student, Test"] == "" and scores["    Points Possible"] == "100.00"


def test_graded_students_missing_from_the_export_stop_it(tmp_path, capsys):
    out = graded(tmp_path, [*CANVAS_CLASS, record("zghost", 77), record("asmith~2", 55,
                                                                        "duplicate")])
    target = tmp_path / "import.csv"
    assert export("canvas", out, CANVAS_ONE, target) == 1
    err = capsys.readouterr().err
    assert "zghost (ok)" in err and "asmith~2 (duplicate)" in err
    assert "decide which counts" in err and "--allow-unmatched" in err
    assert not target.exists()


def test_allow_unmatched_writes_the_others(tmp_path, capsys):
    out = graded(tmp_path, [*CANVAS_CLASS, record("zghost", 77)])
    target = tmp_path / "import.csv"
    assert export("canvas", out, CANVAS_ONE, target, "--allow-unmatched") == 0
    assert "zghost (ok)" in capsys.readouterr().err
    assert_scores_match(target, out, canvas_login, HW2, blank="")


def test_no_match_at_all_suggests_the_download_names(tmp_path, capsys):
    out = graded(tmp_path, [record("smithalice", 90), record("jonesbob", 70)])
    assert export("canvas", out, CANVAS_ONE, tmp_path / "import.csv") == 1
    assert "try --match Student" in capsys.readouterr().err
    target = tmp_path / "by_name.csv"
    assert export("canvas", out, CANVAS_ONE, target, "--match", "Student") == 0
    scores = cells(target, "Student", HW2)
    assert scores["Smith, Alice"] == "90" and scores["Jones, Bob"] == "70"


def test_two_assignment_columns_need_column_and_are_listed(tmp_path, capsys):
    out = graded(tmp_path, CANVAS_CLASS)
    assert export("canvas", out, CANVAS_TWO, tmp_path / "import.csv") == 2
    err = capsys.readouterr().err
    assert f"'{HW1}'" in err and f"'{HW2}'" in err and "--column" in err
    assert "Current Score" not in err  # computed columns are not candidates


@pytest.mark.parametrize("column", [HW2, "hw2 a*", "12345"])
def test_column_picks_by_header_name_or_id(tmp_path, capsys, column):
    out, target = graded(tmp_path, CANVAS_CLASS), tmp_path / "import.csv"
    assert export("canvas", out, CANVAS_TWO, target, "--column", column) == 0
    assert_scores_match(target, out, canvas_login, HW2, blank="")
    assert_only_column_changed(CANVAS_TWO, target, HW2)  # HW1 and the meta rows untouched
    assert target.read_bytes().count(b"\r\n") == CANVAS_TWO.read_bytes().count(b"\r\n")
    err = capsys.readouterr().err
    assert "Patel, Priya" in err and "'EX'" in err  # a grade by hand replaced: said so


def test_a_maximum_other_than_points_possible_is_refused_without_scale(tmp_path, capsys):
    out = graded(tmp_path, [record("asmith", 100, maximum=120), record("bjones", 60,
                                                                       maximum=120)])
    target = tmp_path / "import.csv"
    assert export("canvas", out, CANVAS_ONE, target) == 2
    err = capsys.readouterr().err
    assert "out of 120" in err and "out of 100" in err and "--scale" in err
    assert not target.exists()
    assert export("canvas", out, CANVAS_ONE, target, "--scale") == 0
    scores = cells(target, "SIS Login ID", HW2)
    assert scores["asmith"] == "83.33" and scores["BJones"] == "50"


@pytest.mark.parametrize(("value", "text"), [("83.0000", "83"), ("83.50", "83.5"),
                                             ("1e+02", "100"), ("-0", "0"), ("0.05", "0.05")])
def test_scores_are_written_without_float_noise(value, text):
    assert format_score(Decimal(value)) == text


def test_grades_csv_is_read_by_column_name(tmp_path):
    out = graded(tmp_path, CANVAS_CLASS)
    # another column appended, as the late-submission work does
    text = (out / GRADES).read_text().splitlines()
    rows = [text[0] + ",late"] + [line + ",0" for line in text[1:]]
    (out / GRADES).write_text("\n".join(rows) + "\n")
    target = tmp_path / "import.csv"
    assert export("canvas", out, CANVAS_ONE, target) == 0
    assert_scores_match(target, out, canvas_login, HW2, blank="")


def test_read_grades_names_a_missing_column(tmp_path):
    path = tmp_path / GRADES
    path.write_text("student,max,status\nasmith,100,ok\n")
    with pytest.raises(ValueError, match="no column 'total'"):
        read_grades(path)


def test_canvas_computed_columns_are_not_assignments():
    from autograder.export.gradebook import read_table

    table = read_table(CANVAS_TWO)
    assert [c for c in table.header if CANVAS.is_assignment(table, c)] == [HW1, HW2]
    assert CANVAS.points_possible(table, HW2) == 100


# --- Moodle -----------------------------------------------------------------

def test_moodle_matches_email_by_default(tmp_path, capsys):
    out, target = graded(tmp_path, MOODLE_CLASS), tmp_path / "import.csv"
    assert export("moodle", out, MOODLE_FILE, target, "--column", "HW2 A*") == 0
    assert assert_scores_match(target, out, moodle_email, MOODLE_HW2, blank="-") == 5
    assert_only_column_changed(MOODLE_FILE, target, MOODLE_HW2)
    assert not target.read_bytes().startswith(b"\xef\xbb\xbf")  # none in, none out
    scores = cells(target, "Email address", MOODLE_HW2)
    assert scores["B.Jones@Example.edu"] == "61.25" and scores["dlee@example.edu"] == "-"
    assert "matched on 'Email address'" in capsys.readouterr().out


def test_moodle_lists_its_assignment_columns_not_the_totals(tmp_path, capsys):
    out = graded(tmp_path, MOODLE_CLASS)
    assert export("moodle", out, MOODLE_FILE, tmp_path / "import.csv") == 2
    err = capsys.readouterr().err
    assert "'Assignment: HW1 Dijkstra (Real)'" in err and f"'{MOODLE_HW2}'" in err
    assert "'Quiz: Heuristics check (Real)'" in err and "Course total" not in err


def test_moodle_full_name_matches_a_moodle_download(tmp_path):
    out = graded(tmp_path, [record("Alice Smith", 97), record("Bob_Jones", 61.25),
                            record("dan lee", 0, "no_submission")])
    target = tmp_path / "import.csv"
    assert export("moodle", out, MOODLE_FILE, target, "--column", MOODLE_HW2,
                  "--match", "Full name", "--missing-as-zero") == 0
    scores = cells(target, "Last name", MOODLE_HW2)
    assert scores == {"Smith": "97", "Jones": "61.25", "Wu": "0", "Lee": "0", "Patel": "0"}


def test_moodle_points_possible_is_checked_and_scaled_to(tmp_path, capsys):
    out, target = graded(tmp_path, MOODLE_CLASS), tmp_path / "import.csv"
    assert export("moodle", out, MOODLE_FILE, target, "--column", "HW2 A*",
                  "--points-possible", "50") == 2
    assert "--scale" in capsys.readouterr().err
    assert export("moodle", out, MOODLE_FILE, target, "--column", "HW2 A*",
                  "--points-possible", "50", "--scale") == 0
    scores = cells(target, "ID number", MOODLE_HW2)
    assert scores["S0001"] == "48.5" and scores["S0002"] == "30.63"  # 61.25 / 2, 2 decimals
    assert export("moodle", out, MOODLE_FILE, target, "--column", "HW2 A*", "--scale") == 2
    assert "--points-possible" in capsys.readouterr().err


def test_a_grader_error_score_is_exported_with_a_warning(tmp_path, capsys):
    out = graded(tmp_path, [record("asmith", 70, "grader_error")])
    target = tmp_path / "import.csv"
    assert export("canvas", out, CANVAS_ONE, target) == 0
    assert "asmith: exported the score of a grader_error row" in capsys.readouterr().err
    assert cells(target, "SIS Login ID", HW2)["asmith"] == "70"


# --- bad input: exit 2, a message, no traceback, nothing written -------------

def _duplicated_login(tmp_path: Path) -> Path:
    lines = CANVAS_ONE.read_text(encoding="utf-8-sig").splitlines()
    copy = tmp_path / "twice.csv"
    copy.write_text("\n".join([*lines, lines[2].replace("4101", "4111")]) + "\n")
    return copy


def _not_csv(tmp_path: Path) -> Path:
    path = tmp_path / "gradebook.xlsx"
    path.write_bytes(b"PK\x03\x04\x14\x00\x00\x00\x08\x00" + bytes(range(256)))
    return path


BAD = {
    "no grades.csv": (lambda t: CANVAS_ONE, [], "has no grades.csv", "canvas"),
    "no export file": (lambda t: t / "missing.csv", [], "cannot read", "canvas"),
    "not a CSV": (_not_csv, [], "not UTF-8", "canvas"),
    "no such column": (lambda t: CANVAS_TWO, ["--column", "HW9"], "no assignment column 'HW9'",
                       "canvas"),
    "a computed column": (lambda t: CANVAS_ONE, ["--column", "Current Score"],
                          "not an assignment column", "canvas"),
    "no such match": (lambda t: CANVAS_ONE, ["--match", "Email"], "no column 'Email'",
                      "canvas"),
    "one login twice": (_duplicated_login, [], "several rows for one 'SIS Login ID'", "canvas"),
    "Moodle file to canvas": (lambda t: MOODLE_FILE, [], "not a Canvas gradebook export",
                              "canvas"),
    "Canvas file to moodle": (lambda t: CANVAS_ONE, [], "no assignment column (Moodle",
                              "moodle"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_exits_2_with_a_message(tmp_path, capsys, case):
    make_gradebook, extra, message, lms = BAD[case]
    out = tmp_path / "report"
    out.mkdir()
    if case != "no grades.csv":
        (out / GRADES).write_text(grades_csv(CANVAS_CLASS))
    target = tmp_path / "import.csv"
    assert export(lms, out, make_gradebook(tmp_path), target, *extra) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not target.exists()


def test_two_kit_ids_for_one_student_are_refused(tmp_path, capsys):
    out = graded(tmp_path, [record("asmith", 90), record("ASmith", 80)])
    assert export("canvas", out, CANVAS_ONE, tmp_path / "import.csv") == 2
    assert "'ASmith' and 'asmith'" in capsys.readouterr().err


def test_the_export_is_never_overwritten(tmp_path, capsys):
    out = graded(tmp_path, CANVAS_CLASS)
    gradebook = tmp_path / "export.csv"
    gradebook.write_bytes(CANVAS_ONE.read_bytes())
    assert export("canvas", out, gradebook, gradebook) == 2
    assert "--out is the export itself" in capsys.readouterr().err
    assert gradebook.read_bytes() == CANVAS_ONE.read_bytes()


def test_the_installed_command_fails_cleanly(tmp_path):
    """The real entry point, in a process of its own: exit 2 and one line, no traceback."""
    empty = tmp_path / "report"
    empty.mkdir()
    done = subprocess.run([sys.executable, "-m", "autograder.cli", "export", "moodle",
                           str(empty), "--gradebook", str(MOODLE_FILE), "--out",
                           str(tmp_path / "import.csv")], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 2
    assert done.stderr.startswith("astar-kit export moodle: ") and "Traceback" not in done.stderr
