"""Shared fixtures: the bundled arms, loaded once per test session."""

from __future__ import annotations

from pathlib import Path

import pytest

from passive_arm import BUNDLED_ROBOTS, REST_TO_REST, Arm, Plan, load_arm

REPO = Path(__file__).resolve().parents[1]
URDF_FILES = sorted((REPO / "urdf").glob("*.urdf"))


@pytest.fixture(scope="session")
def arms() -> dict[str, Arm]:
    return {name: load_arm(name) for name in BUNDLED_ROBOTS}


@pytest.fixture(scope="session")
def rrr(arms: dict[str, Arm]) -> Arm:
    return arms["rrr"]


@pytest.fixture(scope="session")
def plan(rrr: Arm) -> Plan:
    """The paper's rest-to-rest plan on the 3R arm (Section 4)."""
    return REST_TO_REST.plan(rrr)
