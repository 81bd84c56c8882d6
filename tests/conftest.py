"""Shared test settings: Hypothesis profiles (the CI profile is derandomised so a red run can be
reproduced), and a synthetic navigation result for the output and figure tests."""

from __future__ import annotations

import os

import pytest
import xarray as xr
from hypothesis import settings
from synthetic import result_dataset

settings.register_profile("ci", max_examples=200, derandomize=True, deadline=None)
settings.register_profile("dev", max_examples=100, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


@pytest.fixture
def result() -> xr.Dataset:
    """A small synthetic navigation result (see ``synthetic.py``)."""
    return result_dataset()
