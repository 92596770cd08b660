"""The kernel layers that confine a probe, applied in the probe before student code.

Everything here runs in the probe process (forked from a warm server, or a
fresh interpreter), between its start and the import of the submission:

- ``confine``: the namespaces, the privilege drop, then Landlock and seccomp,
  in that order;
- ``landlock`` and ``seccomp``: the two kernel filters, through ctypes;
- ``fsview``: what of the file system a probe may see (Landlock's trees, the
  audit hook's policy);
- ``rlimits``: the resource limits, set once the privileges are dropped.

A warm server runs a few of these functions before it forks (it makes the
namespaces the probes join and computes the views they inherit); the
grader's side asks ``confine.user_namespaces_allowed`` to explain a missing
layer. None of it imports the grader's side (``autograder.sandbox``) or the
judge. The audit hook, the Python layer installed last, is ``probe/guard.py``;
the budgets and switches these layers obey are ``autograder/limits.py``.
"""
