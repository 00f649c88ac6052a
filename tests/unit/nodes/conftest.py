"""The rclpy context of the in-process node tests: a reserved ROS domain of their own, localhost
discovery, one rclpy.init per test module."""
import os

import pytest
import rclpy

from satsim_testing import reserve_test_domain


@pytest.fixture(scope="module")
def ros_context(tmp_path_factory):
    os.environ["ROS_DOMAIN_ID"] = str(reserve_test_domain())
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("ROS_LOG_DIR", str(tmp_path_factory.mktemp("roslog")))
    rclpy.init()
    yield
    rclpy.try_shutdown()
