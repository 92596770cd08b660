"""Gradescope: the autograder zip (``astar-kit gradescope-bundle``) and what runs in it."""
