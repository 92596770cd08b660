"""The probe: the only part of the kit that runs student code.

It runs inside the sandbox, one short-lived process per run. It loads the
submission, builds the graded class (the student's stub under test, the kit's
given code and canonical versions of the other stubs), runs the cases of the
request and writes *observations* (plain JSON values) to the observation
channel. It holds no expectations: the judge decides what the observations
are worth.

Everything that executes in the probe process lives in this package: the
session, the cases, the audit hook (``guard``) and the kernel layers the
probe applies to itself before student code (``confinement``). It imports
nothing of the grader (``autograder.sandbox``, the judge, the oracle): of the
rest of the kit, only the assignment's shape and the limits it is given
(``tests/test_layout.py`` checks it).
"""
