"""Start and confine probe processes; collect what they report.

The sandbox never interprets observations: it delivers the events of the
observation channel and says how each run ended (finished, timed out,
crashed). What the process prints, writes or returns as exit code is never a
result.
"""
