"""Shared helpers of the test suite."""
from pathlib import Path

import pytest

from pm_joint_ros.core.parameters import Scenario, load_scenario

CONFIG = Path(__file__).resolve().parent.parent / 'config'


@pytest.fixture(scope='session')
def scenarios() -> dict:
    """Every scenario file of config/, loaded once, by stem."""
    return {path.stem: load_scenario(path) for path in sorted(CONFIG.glob('*.yaml'))}


def scenario(name: str) -> Scenario:
    return load_scenario(CONFIG / f'{name}.yaml')
