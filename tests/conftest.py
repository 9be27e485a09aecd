import os

import pytest
from hypothesis import settings

import frog_env

# Property tests: random examples while developing; in CI (CI=true) a fixed, derandomized
# set, so that a run is reproducible and its cost known.
settings.register_profile("dev", deadline=None)
settings.register_profile("ci", deadline=None, derandomize=True, print_blob=True)
settings.load_profile("ci" if os.environ.get("CI") == "true" else "dev")


@pytest.fixture(scope="session")
def model():
    return frog_env.load_model()


@pytest.fixture(scope="session")
def com_model(model):
    """The shipped model read at the centre of mass: the equation of motion alone, with no
    leg to reach (the operating range and the integrator's accuracy are its own)."""
    return model.with_overrides({"readings": {"velocity_reference": "com"}})


@pytest.fixture(scope="session")
def known_parameters(model):
    """Morphology inside the calibration box, and the targets the model itself gives there:
    a calibration that works fits these back exactly."""
    from frog_env.research import calibration

    truth = {
        "foot.base_half_width": 0.003,
        "foot.tip_half_width": 0.013,
        "foot.length": 0.036,
        "body.frontal_area": 4e-4,
        "stroke.duration": 0.065,
    }
    targets = calibration.target_values(
        calibration.with_parameters(model, {}, list(truth), list(truth.values()))
    )
    return truth, targets
