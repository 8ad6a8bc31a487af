"""Shared test set-up: every test run gets its own FE cache directory.

The CLI caches FE stages in the user's cache directory
(:mod:`discsqueal.analysis.cache`); tests must never read or fill it, so the
cache is pointed at a fresh temporary folder for the whole session.
"""

from __future__ import annotations

import os
import tempfile

import pytest


@pytest.fixture(autouse=True, scope="session")
def _isolated_fe_cache():
    with tempfile.TemporaryDirectory(prefix="discsqueal-test-cache-") as d:
        old = os.environ.get("DISCSQUEAL_CACHE_DIR")
        os.environ["DISCSQUEAL_CACHE_DIR"] = d
        try:
            yield d
        finally:
            if old is None:
                os.environ.pop("DISCSQUEAL_CACHE_DIR", None)
            else:
                os.environ["DISCSQUEAL_CACHE_DIR"] = old
