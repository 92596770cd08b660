"""``astar-kit export``: the kit's grades into an LMS gradebook's import file.

``canvas`` and ``moodle`` each read the gradebook CSV their LMS exports, fill
the homework's column from an ``astar-kit grade`` folder's grades.csv and
write a file the LMS imports; ``gradebook`` holds what they share.
"""
