"""``nbgrader export`` for the course: nbgrader's CSV, plus whether and how late each hand-in was.

nbgrader's CSV has the due date, the submission time and the penalty, but
a late submission with no penalty configured looks like any other. The
course config names :class:`LateCsvExportPlugin` (``c.ExportApp.plugin_class``):
the same file, every column as nbgrader writes it, and two more at the end,
``late`` (``yes`` or empty) and ``seconds_late``, by nbgrader's own rule
(``SubmittedAssignment.total_seconds_late``: the time against the due date
plus any extension).
"""

from __future__ import annotations

from pathlib import Path

from nbgrader.plugins import CsvExportPlugin

LATE_COLUMNS = ("late", "seconds_late")
# nbgrader's own columns before the first free-text one (last_name), so
# they can be read from a line it wrote without quoting
ASSIGNMENT_COLUMN, STUDENT_COLUMN = 0, 3


class LateCsvExportPlugin(CsvExportPlugin):
    """nbgrader's CSV export with ``late`` and ``seconds_late`` appended to each row."""

    def export(self, gradebook) -> None:
        """Write nbgrader's CSV, then add the two lateness columns to it."""
        super().export(gradebook)
        path = Path(self.to or "grades.csv")
        lines = path.read_text(encoding="utf-8").splitlines()
        if not lines:
            return
        rows = [lines[0] + "," + ",".join(LATE_COLUMNS)]
        rows += [line + "," + ",".join(_late_cells(gradebook, line)) for line in lines[1:]]
        path.write_text("\n".join(rows) + "\n", encoding="utf-8")


def _late_cells(gradebook, line: str) -> tuple[str, str]:
    from nbgrader.api import MissingEntry

    cells = line.split(",")
    try:
        submission = gradebook.find_submission(cells[ASSIGNMENT_COLUMN], cells[STUDENT_COLUMN])
    except (MissingEntry, IndexError):
        return "", ""  # nothing handed in: nothing late
    seconds = submission.total_seconds_late
    if seconds <= 0:
        return "", ""
    return "yes", f"{seconds:.3f}".rstrip("0").rstrip(".")
