"""Late submissions in the nbgrader course: the penalty plugin, lateness from the gradebook.

nbgrader computes a late penalty inside its autograde, with the plugin
``c.AssignLatePenalties.plugin_class`` names; its own plugin gives none by
default, or the whole score (``penalty_method = "zero"``), for every
assignment alike. :class:`LatePenalty` takes a share of the score per
started day late, set per assignment::

    c.AssignLatePenalties.plugin_class = "autograder.nbgrader.late.LatePenalty"
    c.LatePenalty.percent_per_day = {"hw2": 10}

``astar-kit nbgrader autograde`` applies the same configured plugin to the
scores it writes (:func:`assign_late_penalties`), so both ways of grading
give a late submission the same penalty, and :func:`lateness` tells the
kit's grades.csv and summary who is late and by how much, by nbgrader's
rule (the submission time in ``timestamp.txt`` against the due date plus
any extension).
"""

from __future__ import annotations

import math

from nbgrader.plugins import LateSubmissionPlugin
from traitlets import Dict, Float, Unicode

from autograder.late import Lateness, by_time

DAY = 86400.0
TIMESTAMP_SOURCE = "nbgrader's timestamp.txt"


class LatePenalty(LateSubmissionPlugin):
    """A percentage of the score lost per started day late, per assignment.

    An assignment without an entry in ``percent_per_day`` falls back to
    nbgrader's ``penalty_method`` (``none`` by default).
    """

    percent_per_day = Dict(
        key_trait=Unicode(), value_trait=Float(), default_value={},
        help="Assignment id -> percent of the notebook's score taken off per started day "
             "(24 h) late, e.g. {'hw2': 10}: 30 s late costs 10 %, 25 h late 20 %; never "
             "more than the score.",
    ).tag(config=True)

    def late_submission_penalty(self, student_id: str, score: float,
                                total_seconds_late: float) -> float | None:
        """Return the penalty for ``score`` handed in ``total_seconds_late`` seconds late."""
        # nbgrader's AssignLatePenalties (our parent) knows the assignment.
        percent = self.percent_per_day.get(getattr(self.parent, "assignment_id", None))
        if percent is None:
            return super().late_submission_penalty(student_id, score, total_seconds_late)
        days = math.ceil(total_seconds_late / DAY)
        return score * min(1.0, days * percent / 100.0)


def lateness(coursedir, gradebook, assignment: str, students: list[str]) -> dict[str, Lateness]:
    """Student -> how late their submission of ``assignment`` is, for those who are late.

    Read-only, before grading: the time nbgrader's collect wrote in
    ``timestamp.txt``, the gradebook's due date and any extension the
    student already has.
    """
    from nbgrader.api import MissingEntry

    due = gradebook.find_assignment(assignment).duedate
    found = {}
    for student in students:
        folder = coursedir.format_path(coursedir.submitted_directory, student, assignment)
        submitted = coursedir.get_existing_timestamp(folder)
        try:
            extension = gradebook.find_submission(assignment, student).extension
        except MissingEntry:
            extension = None
        late = by_time(submitted, due, extension, source=TIMESTAMP_SOURCE)
        if late is not None:
            found[student] = late
    return found


def assign_late_penalties(config, gradebook, assignment: str, student: str) -> float:
    """Set the late penalty of each of the student's notebooks as nbgrader's autograde would.

    The plugin is the one the course config names, the penalty is clamped
    to ``[0, score]`` by nbgrader's own check, and a submission on time has
    none. Call it after the scores are committed (a notebook's score is
    read from its grades). Returns the total penalty.
    """
    from nbgrader.preprocessors import AssignLatePenalties

    submission = gradebook.find_submission(assignment, student)
    seconds = submission.total_seconds_late
    assigner = AssignLatePenalties(config=config)
    assigner.assignment_id, assigner.student_id = assignment, student
    assigner.init_plugin()
    total = 0.0
    for notebook in submission.notebooks:
        notebook.late_submission_penalty = None
        if seconds > 0:
            penalty = assigner.plugin_inst.late_submission_penalty(student, notebook.score,
                                                                   seconds)
            if penalty is not None:
                notebook.late_submission_penalty = assigner._check_late_penalty(notebook,
                                                                                penalty)
                total += notebook.late_submission_penalty
    return total

