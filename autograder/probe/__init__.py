"""The probe: the only part of the kit that runs student code.

It runs inside the sandbox, one short-lived process per run. It loads the
submission, builds the graded class (the student's stub under test, the kit's
given code and canonical versions of the other stubs), runs the cases of the
request and writes *observations* (plain JSON values) to the observation
channel. It holds no expectations: the judge decides what the observations
are worth.
"""
