import pytest

import frog_env


@pytest.fixture(scope="session")
def model():
    return frog_env.load_model()
