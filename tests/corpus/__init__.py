"""A corpus of sample submissions with the rubric tests each one must fail.

``variants.VARIANTS`` describes each submission (a bug, a correct-but-different
solution or a broken file) and predicts its failures; ``materialize`` writes
them out as ``<dest>/<name>/P1_astar.py`` for the grader to grade.
"""
