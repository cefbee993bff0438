"""Shared fixtures. The helpers (lattices, registries) live in particleflow.testing, which the
tests import directly; compiled loops are shared by all tests."""

from __future__ import annotations

import pytest

from particleflow.testing import REGISTRY


@pytest.fixture(scope="session")
def registry():
    return REGISTRY
