"""The error hierarchy (formation_gym/errors.py) survives pickling: errors cross process pools intact."""

import pickle

import numpy as np
import pytest

from formation_gym.errors import ConfigError, MissingDependencyError, NonFiniteInputError, SuiteFileError


@pytest.mark.parametrize(
    "error",
    [
        ConfigError("inertia.ixx", -1.0, "must be > 0", "quad.yaml"),
        SuiteFileError("controller_abi", 0, "this build's controller ABI is 1", "suite.yaml"),
        NonFiniteInputError("action", np.array([np.nan, 1.0])),
        MissingDependencyError("ompl", "formation_gym[planners]"),
    ],
)
def test_errors_round_trip_through_pickle_with_their_fields_and_message(error):
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is type(error)
    assert str(copy) == str(error)
    assert {key: repr(value) for key, value in vars(copy).items()} == {key: repr(value) for key, value in vars(error).items()}
