"""Shared fixtures: the bundled booms and the paper's cases."""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

import boomplan

# Property tests (test_properties.py): a fixed, database-free example sequence and a small
# budget in CI; BOOMPLAN_HYPOTHESIS_EXAMPLES=2000 runs a longer search.
settings.register_profile(
    "boomplan",
    max_examples=int(os.environ.get("BOOMPLAN_HYPOTHESIS_EXAMPLES", "20")),
    derandomize=True,
    database=None,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("boomplan")


@pytest.fixture(scope="session")
def boom() -> boomplan.BoomModel:
    return boomplan.paper_boom()


@pytest.fixture(scope="session")
def boom5() -> boomplan.BoomModel:
    return boomplan.second_boom()


@pytest.fixture(scope="session")
def q_paper(boom) -> np.ndarray:
    """The paper's pose of §5.3, Θ = [75, 140, 150, 150, 130, 90] deg."""
    return boom.q_from_degrees(slew=0, boom=[75, 140, 150, 150, 130, 90])


def random_configurations(boom, count: int, seed: int, margin: float = 0.0) -> np.ndarray:
    """Uniform random configurations inside the limits (shrunk by ``margin`` rad)."""
    rng = np.random.default_rng(seed)
    return rng.uniform(boom.lower + margin, boom.upper - margin, size=(count, boom.nq))


@pytest.fixture
def default_pool_at_once(monkeypatch):
    """plan_many's own pool starts at once, as for a big batch: the tests of the pool's
    workings use small batches, which plan_many would plan in the caller alone (its
    choice itself: tests/test_batch.py's ``small batch`` tests)."""
    from boomplan.planning import batch

    monkeypatch.setattr(batch, "POOL_SURE_TARGETS", 0)
