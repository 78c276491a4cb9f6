"""Fixtures of the family tests: a small family of synthetic machines."""

import pytest

from family_fixtures import synthetic_family


@pytest.fixture(scope="module")
def family():
    return synthetic_family()
