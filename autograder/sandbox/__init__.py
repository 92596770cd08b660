"""Start probe processes, feed them requests, collect what they report.

This is the grader's side of the trust boundary: nothing here runs in a
probe (the probe confines itself, ``autograder.probe.confinement``), and
nothing here imports the judge, the oracle or the reference, since the warm
server is forked into every probe (``tests/test_layout.py``).

The sandbox never interprets observations: it delivers the events of the
observation channel and says how each run ended (finished, timed out,
crashed). What the process prints, writes or returns as exit code is never a
result.
"""
