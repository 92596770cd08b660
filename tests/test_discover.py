"""Discovery: every input layout yields one row per student, none dropped."""

from __future__ import annotations

import zipfile
from datetime import datetime
from pathlib import Path

import pytest

from autograder.cli import main
from autograder.grade.archive import MAX_SOURCE_BYTES, safe_member_path
from autograder.grade.discover import InputError, discover
from autograder.grade.records import source_of
from autograder.late import parse_time

CODE = "class AStar:\n    pass\n"


def write(path: Path, text: str = CODE) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def by_id(found) -> dict:
    return {s.student: s for s in found.submissions}


def find(*paths, **options) -> dict:
    return by_id(discover([str(p) for p in paths], **options))


# ---------------------------------------------------------------- folders


def test_folder_of_student_folders_keeps_every_student(tmp_path):
    write(tmp_path / "ada" / "P1_astar.py")
    write(tmp_path / "bo" / "hw2" / "deep" / "P1_astar.py")
    (tmp_path / "cy").mkdir()
    write(tmp_path / "di" / "astar.py", "print('no class here')\n")
    write(tmp_path / "di" / "notes.txt", "hi")
    found = find(tmp_path)
    assert sorted(found) == ["ada", "bo", "cy", "di"]
    assert found["bo"].path == tmp_path / "bo" / "hw2" / "deep" / "P1_astar.py"
    assert found["cy"].path is None and "is empty" in found["cy"].problem
    assert found["di"].path is None
    assert "no P1_astar.py" in found["di"].problem
    assert "astar.py" in found["di"].problem and "notes.txt" in found["di"].problem


def test_a_case_variant_of_the_name_is_the_submission(tmp_path):
    write(tmp_path / "ada" / "p1_ASTAR.PY")
    ada = find(tmp_path)["ada"]
    assert ada.path == tmp_path / "ada" / "p1_ASTAR.PY" and ada.note is None


@pytest.mark.parametrize("name", ["P1_astar_final.py", "astar.py", "P1_astar.py.py"])
def test_a_renamed_file_that_defines_astar_is_graded_with_a_note(tmp_path, name):
    write(tmp_path / "ada" / name)
    write(tmp_path / "ada" / "helpers.py", "def helper():\n    return 1\n")
    ada = find(tmp_path)["ada"]
    assert ada.path == tmp_path / "ada" / name
    assert ada.note == (f"no P1_astar.py in the folder; graded {name}, which defines "
                        "class AStar")


def test_among_several_files_the_one_defining_astar_is_graded(tmp_path):
    write(tmp_path / "ada" / "scratch.py", "x = 1\n")
    write(tmp_path / "ada" / "hw" / "planner.py")
    write(tmp_path / "ada" / "hw" / "old_astar.py")
    ada = find(tmp_path)["ada"]
    assert ada.path == tmp_path / "ada" / "hw" / "old_astar.py"
    assert ada.note.endswith("(so do hw/planner.py)")


def test_a_folder_whose_files_define_no_astar_has_no_submission(tmp_path):
    write(tmp_path / "ada" / "P1_astar_final.py", "# class AStar is still to come\n")
    ada = find(tmp_path)["ada"]
    assert ada.path is None
    assert ada.problem == ("no P1_astar.py in the folder ada/ (it holds: "
                           "P1_astar_final.py)")


def test_os_litter_does_not_count(tmp_path):
    write(tmp_path / "ada" / ".DS_Store", "x")
    write(tmp_path / "ada" / "__MACOSX" / "P1_astar.py")
    write(tmp_path / "bo" / "P1_astar.py")
    found = find(tmp_path)
    assert found["ada"].path is None and "is empty" in found["ada"].problem


def test_shallowest_file_wins_and_the_others_are_noted(tmp_path):
    write(tmp_path / "ada" / "old" / "P1_astar.py")
    write(tmp_path / "ada" / "P1_astar.py")
    write(tmp_path / "bo" / "P1_astar.py")
    ada = find(tmp_path)["ada"]
    assert ada.path == tmp_path / "ada" / "P1_astar.py"
    assert "old/P1_astar.py" in ada.note


def test_lms_renamed_file_inside_a_student_folder_is_found(tmp_path):
    write(tmp_path / "ada" / "P1_astar-1.py")
    write(tmp_path / "bo" / "P1_astar (2).py")
    found = find(tmp_path)
    assert found["ada"].path.name == "P1_astar-1.py"
    assert found["bo"].path.name == "P1_astar (2).py"


def test_a_single_student_folder(tmp_path):
    write(tmp_path / "ada" / "P1_astar.py")
    assert list(find(tmp_path / "ada")) == ["ada"]


def test_empty_argument_folder_is_an_error(tmp_path):
    with pytest.raises(InputError, match="empty folder"):
        discover([str(tmp_path)])


def test_missing_argument_is_an_error(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        discover([str(tmp_path / "nope")])


# ----------------------------------------------------------- single files


def test_single_files(tmp_path):
    a = write(tmp_path / "ada" / "P1_astar.py")
    b = write(tmp_path / "bo.py")
    c = write(tmp_path / "x" / "cy_1234_5678_P1_astar.py")
    found = find(a, b, c)
    assert found["ada"].path == a and found["bo"].path == b and found["cy"].path == c


# ---------------------------------------------------------------- nbgrader


def nbgrader_tree(root: Path, layout: dict[str, list[str]]) -> Path:
    submitted = root / "submitted"
    for student, assignments in layout.items():
        (submitted / student).mkdir(parents=True)
        for assignment in assignments:
            write(submitted / student / assignment / "P1_astar.py")
            write(submitted / student / assignment / "timestamp.txt", "2024-01-01 00:00:00")
    return submitted


def test_nbgrader_tree_student_is_the_nbgrader_folder(tmp_path):
    submitted = nbgrader_tree(tmp_path, {"s1": ["hw2"], "s2": ["hw2"], "s3": []})
    found = find(submitted)
    assert sorted(found) == ["s1", "s2", "s3"]
    assert found["s1"].path == submitted / "s1" / "hw2" / "P1_astar.py"
    assert found["s3"].path is None and "no submission of hw2" in found["s3"].problem


def test_nbgrader_several_assignments_need_a_choice(tmp_path):
    submitted = nbgrader_tree(tmp_path, {"s1": ["hw1", "hw2"], "s2": ["hw2"]})
    with pytest.raises(InputError, match="--assignment"):
        discover([str(submitted)])
    found = find(submitted, assignment="hw1")
    assert found["s1"].path == submitted / "s1" / "hw1" / "P1_astar.py"
    assert found["s2"].path is None and "hw1" in found["s2"].problem


def test_nbgrader_course_folder(tmp_path):
    nbgrader_tree(tmp_path, {"s1": ["hw2"]})
    write(tmp_path / "nbgrader_config.py", "c = get_config()\n")
    write(tmp_path / "source" / "hw2" / "P1_astar.py")
    assert list(find(tmp_path)) == ["s1"]


def test_nbgrader_timestamps_against_the_due_date(tmp_path):
    submitted = nbgrader_tree(tmp_path, {"s1": ["hw2"], "s2": ["hw2"]})
    (submitted / "s2" / "hw2" / "timestamp.txt").write_text("2024-01-01 00:00:11.750000 UTC")
    found = find(submitted, due=parse_time("2024-01-01 00:00:00 UTC"))
    assert found["s1"].late is None  # handed in exactly at the due date
    assert found["s2"].late.seconds == 11.75
    assert "nbgrader's timestamp.txt" in found["s2"].late.evidence
    assert find(submitted)["s2"].late is None  # no due date: nothing says late


def test_nbgrader_tree_under_another_name_is_recognised_by_timestamps(tmp_path):
    nbgrader_tree(tmp_path, {"s1": ["hw2"], "s2": ["hw2"]})
    renamed = tmp_path / "collected"
    (tmp_path / "submitted").rename(renamed)
    assert find(renamed)["s2"].path == renamed / "s2" / "hw2" / "P1_astar.py"


# --------------------------------------------------------------------- LMS

LMS_FILES = [
    "adalovelace_1001_5001_P1_astar.py",         # Canvas
    "bohr_LATE_1002_5002_P1_astar-1.py",         # Canvas, late, re-uploaded
    "Cy Young_1003_assignsubmission_file_P1_astar.py",   # Moodle
    "HW2_dijk_attempt_2024-02-01-23-59-59_P1_astar.py",  # Blackboard
    "eve_1005_5005_sim_astar.ipynb",             # only a notebook: no_submission
    "fay_1006_5006_P1_astar.py",
    "fay_1006_5007_P1_astar-1.py",               # a second file: duplicate
]


def lms_folder(root: Path) -> Path:
    for name in LMS_FILES:
        write(root / name)
    return root


def test_lms_folder_default_patterns(tmp_path):
    found = find(lms_folder(tmp_path / "download"))
    assert sorted(found) == ["Cy_Young", "adalovelace", "bohr", "dijk", "eve", "fay", "fay~2"]
    assert found["bohr"].path.name == "bohr_LATE_1002_5002_P1_astar-1.py"
    assert found["eve"].path is None and "sim_astar.ipynb" in found["eve"].problem
    assert found["fay~2"].duplicate_of == "fay" and "duplicate" in found["fay~2"].note
    assert "fay~2" in found["fay"].note


# One table for both paths: astar-kit grade (here) and nbgrader's zip_collect
# with the course's collector (test_nbgrader.py). name -> (student id, marked
# late by the LMS, the time the name carries).
LMS_NAMES = {
    "adalovelace_1001_5001_P1_astar.py": ("adalovelace", False, None),        # Canvas
    "erin_late_1005_5005_P1_astar-1.py": ("erin", True, None),                 # late, re-upload
    "frank_LATE_1006_5006_P1_astar.py": ("frank", True, None),                 # late, capitals
    "mary_jane_1007_5007_P1_astar.py": ("mary_jane", False, None),             # a _ in the login
    "Cy Young_1003_assignsubmission_file_P1_astar.py": ("Cy_Young", False, None),   # Moodle
    "HW2_dijk_attempt_2024-02-01-23-59-59_P1_astar.py":                         # Blackboard
        ("dijk", False, datetime(2024, 2, 1, 23, 59, 59)),
}


@pytest.mark.parametrize("name", LMS_NAMES)
def test_each_lms_name_gives_the_student_the_mark_and_the_time(tmp_path, name):
    student, marked, time = LMS_NAMES[name]
    (found,) = find(write(tmp_path / "download" / name)).values()
    assert found.student == student  # never the late mark
    assert found.path.name == name
    assert (found.late_mark is not None) == marked
    assert found.submitted_at == time
    assert (found.late is not None) == marked  # no due date: only a mark says late


def test_a_time_in_the_name_is_late_after_the_due_date(tmp_path):
    download = lms_folder(tmp_path / "download")
    early = find(download, due=parse_time("2024-02-02 00:00:00"))
    assert early["dijk"].late is None
    found = find(download, due=parse_time("2024-02-01 23:00:00"))
    assert found["dijk"].late.seconds == 3599
    assert found["bohr"].late.seconds is None  # Canvas says late, not by how much
    assert found["adalovelace"].late is None


def test_lms_pattern_is_configurable(tmp_path):
    write(tmp_path / "d" / "hw2-ada-P1_astar.py")
    write(tmp_path / "d" / "hw2-bo-P1_astar.py")
    found = find(tmp_path / "d", lms_patterns=[r"hw2-(?P<student>[a-z]+)-"])
    assert sorted(found) == ["ada", "bo"]


@pytest.mark.parametrize("pattern, message", [
    (r"(?P<login>\w+)_", "no named group"),
    (r"(?P<student>[a-z", "not a valid regex"),
])
def test_bad_lms_patterns_are_refused(tmp_path, pattern, message):
    write(tmp_path / "ada" / "P1_astar.py")
    with pytest.raises(InputError, match=message):
        discover([str(tmp_path)], lms_patterns=[pattern])


def test_same_folder_twice_gives_a_duplicate_row(tmp_path):
    write(tmp_path / "ada" / "P1_astar.py")
    found = find(tmp_path / "ada", tmp_path / "ada")
    assert sorted(found) == ["ada", "ada~2"]
    assert found["ada~2"].duplicate_of == "ada"


# --------------------------------------------------------------------- zips


def make_zip(path: Path, members: dict[str, bytes]) -> Path:
    with zipfile.ZipFile(path, "w") as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return path


def test_lms_zip(tmp_path):
    archive = make_zip(tmp_path / "download.zip", {
        name: CODE.encode() for name in LMS_FILES})
    found = discover([str(archive)], workspace=tmp_path / "scratch")
    ids = by_id(found)
    assert sorted(ids) == ["Cy_Young", "adalovelace", "bohr", "dijk", "eve", "fay", "fay~2"]
    assert ids["adalovelace"].origin == f"{archive}:adalovelace_1001_5001_P1_astar.py"
    assert ids["adalovelace"].path.read_text() == CODE


def test_zip_is_read_safely(tmp_path):
    archive = make_zip(tmp_path / "class.zip", {
        "class/ada/P1_astar.py": CODE.encode(),
        "class/../../evil.py": b"x",
        "/etc/evil.py": b"x",
        "class\\..\\..\\evil2.py": b"x",
        "__MACOSX/class/ada/._P1_astar.py": b"junk",
        "class/bo/P1_astar.py": b"#" * (MAX_SOURCE_BYTES + 5000),
        "class/cy/": b"",
    })
    scratch = tmp_path / "scratch"
    found = discover([str(archive)], workspace=scratch)
    ids = by_id(found)
    assert sorted(ids) == ["ada", "bo", "cy"]
    assert ids["cy"].path is None and "is empty" in ids["cy"].problem
    source, problem = source_of(ids["bo"])
    assert source is None and "1 MiB" in problem
    assert sum("unsafe name" in w for w in found.warnings) == 3
    assert not (tmp_path / "evil.py").exists() and not (tmp_path / "evil2.py").exists()
    assert all(p.resolve().is_relative_to(scratch.resolve()) for p in scratch.rglob("*"))
    assert not list(scratch.rglob("__MACOSX"))


def test_zip_of_an_nbgrader_tree(tmp_path):
    archive = make_zip(tmp_path / "submitted.zip", {
        "submitted/s1/hw2/P1_astar.py": CODE.encode(),
        "submitted/s1/hw2/timestamp.txt": b"t",
        "submitted/s2/hw2/timestamp.txt": b"t",
    })
    ids = by_id(discover([str(archive)], workspace=tmp_path / "scratch"))
    assert ids["s1"].path.name == "P1_astar.py" and ids["s2"].path is None


def test_a_broken_zip_is_an_input_error(tmp_path):
    bad = tmp_path / "bad.zip"
    bad.write_bytes(b"PK not really")
    with pytest.raises(InputError, match="not a readable zip"):
        discover([str(bad)])


@pytest.mark.parametrize("name, safe", [
    ("a/b.py", "a/b.py"), ("./a//b.py", "a/b.py"), ("../a.py", None), ("/a.py", None),
    ("a/../../b.py", None), ("C:/a.py", None), ("a\\..\\..\\b.py", None), ("", None),
])
def test_safe_member_path(name, safe):
    result = safe_member_path(name)
    assert (None if result is None else result.as_posix()) == safe


# ---------------------------------------------------------------------- CLI


def test_list_shows_the_derived_ids(tmp_path, capsys):
    lms_folder(tmp_path / "download")
    assert main(["grade", str(tmp_path / "download"), "--out", str(tmp_path / "o"),
                 "--list"]) == 0
    out = capsys.readouterr().out
    for line in ("adalovelace", "no_submission", "duplicate", "found 7 students"):
        assert line in out
    assert not (tmp_path / "o").exists()


def test_grade_exits_1_when_a_student_found_has_no_row(capsys):
    from autograder.grade.command import _without_row
    from autograder.grade.submission import Submission
    from autograder.record import GradingRecord

    found = [Submission("ada", None, "x"), Submission("bo", None, "y")]
    assert _without_row(found, [GradingRecord("ada")]) == 1
    assert "1 students have no grade: bo" in capsys.readouterr().err
    assert _without_row(found, [GradingRecord("ada"), GradingRecord("bo")]) == 0


def test_help_documents_the_lms_patterns(capsys):
    with pytest.raises(SystemExit):
        main(["grade", "--help"])
    out = capsys.readouterr().out
    for text in ("<login>_<id>_<subid>_P1_astar.py", "_LATE_", "P1_astar-1.py",
                 "--lms-pattern", "--assignment", "submitted/<student>/<assignment>"):
        assert text in out
