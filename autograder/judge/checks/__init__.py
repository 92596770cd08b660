"""The rubric's checks, one module per stub.

Every check turns observations into a Verdict; none of them runs student
code. Each module exposes ``TESTS``: a tuple of :class:`~autograder.judge.rubric.Test`.
"""
