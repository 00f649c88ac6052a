"""The environment node publishes no torque topic of a disturbance model that is off (its zeros
would only load the graph and the bag), and every other one."""
import pytest

from satsim_testing import scenario_params
from sat_dynamics.environment import EnvironmentModel
from sat_dynamics.environment_node import TORQUE_TOPICS, published_torques
from sat_dynamics.plant import build_plant

OFF_SWITCHES = {"body_magnetism": "body_magnetism.enabled", "aerodynamic": "aerodynamic.enabled",
                "solar_pressure": "solar.enabled"}


def topics(name, overrides=()):
    p = scenario_params(name, list(overrides), node="environment")
    return [t for _, t in published_torques(EnvironmentModel.from_parameters(p, build_plant(p, [0]), [0]))]


def test_every_model_on_publishes_every_torque():
    overrides = [(switch, True) for switch in OFF_SWITCHES.values()]
    assert topics("default", overrides) == list(TORQUE_TOPICS.values())


@pytest.mark.parametrize("key", sorted(OFF_SWITCHES))
def test_a_model_that_is_off_publishes_nothing(key):
    overrides = [(switch, s_key != key) for s_key, switch in OFF_SWITCHES.items()]
    got = topics("default", overrides)
    assert TORQUE_TOPICS[key] not in got
    assert got == [t for k, t in TORQUE_TOPICS.items() if k != key]


def test_reference_bdot_publishes_gravity_gradient_held_and_total():
    # the Basilisk reference case: gravity gradient only; held (the dynamics' lockstep input)
    # and total go out at every tick whatever is on
    assert topics("reference_bdot") == [TORQUE_TOPICS[k] for k in ("gravity_gradient", "held", "total")]
