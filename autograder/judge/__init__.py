"""The judge: trusted, never imports student code.

It holds the rubric and its expectations, sends the probe the cases to run,
and recomputes every claim from the observations with its own oracle.
"""
