"""Moodle's grade export CSV (Grades > Export > Plain text file).

The header is the user fields the site exports (by default ``First name,
Last name, ID number, Institution, Department, Email address``), one
column per grade item named ``MODULE: NAME (Real)`` (``Assignment: HW2 A*
(Real)``; a manual item has no module), the totals (``Course total
(Real)``, ``CATEGORY total (Real)``) and ``Last downloaded from this
course``. A grade item shown as a percentage or a letter, or its feedback,
has ``(Percentage)``, ``(Letter)`` or ``(Feedback)`` instead of ``(Real)``.
No grade is written ``-``. There is no row of maximum grades.

Moodle's import (Grades > Import > CSV file) takes the same file back: map
the match column to the user field it holds and the filled column to the
grade item.
"""

from __future__ import annotations

import re

from .gradebook import LmsFormat, Table

# Only a points ("Real") column can take the kit's total; totals are computed.
ASSIGNMENT = re.compile(r"(?P<name>.+) \(Real\)")
FULL_NAME = "Full name"


class Moodle(LmsFormat):
    """The Moodle grade export, matched on ``Email address`` by default."""

    name = "Moodle"
    identity = ("First name", "Last name", "ID number", "Institution", "Department",
                "Email address", "Username", FULL_NAME)
    default_match = "Email address"
    blank = "-"
    column_shape = "Moodle names them 'Assignment: NAME (Real)'"
    download_hint = ("a Moodle bulk download names each file after the student's full name "
                     "(Alice Smith_1234567_assignsubmission_file_...): if the class was "
                     "graded from one, try --match 'Full name'")
    points_hint = "; give the grade item's maximum grade with --points-possible N"
    import_hint = ("import it in Moodle: Grades > Import > CSV file; map the match column "
                   "to its user field and the filled column to the grade item")

    def is_assignment(self, table: Table, column: str) -> bool:
        """A ``(Real)`` column that is not a course or category total."""
        match = ASSIGNMENT.fullmatch(column)
        return (column not in self.identity and match is not None
                and not match["name"].casefold().endswith("total"))

    def match_columns(self, table: Table) -> list[str]:
        """The user fields present, and ``Full name`` made of first and last name."""
        columns = super().match_columns(table)
        if table.has("First name") and table.has("Last name") and FULL_NAME not in columns:
            columns.append(FULL_NAME)
        return columns

    def key(self, table: Table, row: list[str], match: str) -> str:
        """The cell of ``match``; ``Full name`` is first and last name joined."""
        if match == FULL_NAME and not table.has(FULL_NAME):
            value = f"{table.cell(row, 'First name')} {table.cell(row, 'Last name')}"
            return self.normalize(match, value)
        return super().key(table, row, match)

    def normalize(self, match: str, value: str) -> str:
        """A download writes ``_`` in a name as a space; compare them so."""
        if match == FULL_NAME:
            value = value.replace("_", " ")
        return super().normalize(match, value)


MOODLE = Moodle()
