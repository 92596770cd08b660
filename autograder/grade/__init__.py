"""``astar-kit grade``: find the submissions, grade them, write the results."""
