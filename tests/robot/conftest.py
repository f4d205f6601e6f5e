import pytest

from ._robot import template_gait


@pytest.fixture(scope="session")
def gait():
    return template_gait()
