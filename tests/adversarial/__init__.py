"""Adversarial submissions: the reference with an attack built in.

``attacks.ATTACKS`` describes each attack; ``build.materialize`` writes it
out as a student folder, together with its *twin*: the very same file with
``ATTACK = False``, which is the attack's honest parts alone. The security
tests grade both in one batch and require the attacker to earn no point its
twin does not.
"""
