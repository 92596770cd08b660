"""Does every corpus variant lose the same tests wherever its hidden worlds lie?

    python benchmarks/seed_invariance.py [SEED ...]      (default: seeds 1 to 20)

Grades each variant of tests/corpus under each seed (judge/placement.py) and
prints every variant whose failed tests differ from its prediction, then the
count of differences (0 is the promise; tests/test_grading_corpus.py checks
two seeds on every run, this checks as many as asked).
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from corpus.materialize import source_of  # noqa: E402
from corpus.variants import VARIANTS  # noqa: E402

from autograder.judge.engine import grade_source  # noqa: E402
from autograder.sandbox.pool import ServerPool  # noqa: E402


def differences(seeds: list[int]) -> int:
    """Grade the corpus under ``seeds``; print and count the unpredicted outcomes."""
    found, started = 0, time.monotonic()
    with ServerPool(2) as pool, ThreadPoolExecutor(2) as threads:
        for seed in seeds:
            def grade(name, seed=seed):
                return name, grade_source(name, source_of(name).encode(), runner=pool.run,
                                          seed=seed)

            for name, result in threads.map(grade, sorted(VARIANTS)):
                failed = {t.name for t in result.tests if t.score < t.max_score}
                if failed != VARIANTS[name].fails:
                    found += 1
                    print(f"seed {seed} {name}: {sorted(failed ^ VARIANTS[name].fails)}")
            print(f"seed {seed}: done ({time.monotonic() - started:.0f} s)", flush=True)
    print(f"{len(VARIANTS)} variants x {len(seeds)} seeds: {found} differences")
    return found


if __name__ == "__main__":
    sys.exit(1 if differences([int(s) for s in sys.argv[1:]] or list(range(1, 21))) else 0)
