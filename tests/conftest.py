"""Shared fixtures: the paper's bundled cases."""
import pytest

from moorline.io.config import load_config


@pytest.fixture(scope="session")
def case():
    """``case("A")`` -> the bundled LineModel xiong2016-A (fresh each call)."""
    return lambda letter: load_config(f"xiong2016-{letter}")
