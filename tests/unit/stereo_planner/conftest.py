import pytest

from stereo_planner.planner import PlannerOptions, StereoTask, plan_stereo_pair


@pytest.fixture(scope="session")
def fig35_exact():
    """Paper's Fig. 3-5 case (L_u = 550 km, p = 200 km, 45 deg, Earth rotation on), exact."""
    return plan_stereo_pair(StereoTask(), PlannerOptions(method="exact"))


@pytest.fixture(scope="session")
def fig35_printed():
    return plan_stereo_pair(StereoTask(), PlannerOptions(method="printed"))
