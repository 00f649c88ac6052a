from setuptools import find_packages, setup

package_name = "sat_sim"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="satsim developers",
    maintainer_email="dev@satsim.invalid",
    description="Run tooling: scenarios and parameters, lockstep launcher, MCAP recorder, in-process driver.",
    license="Apache-2.0",
    entry_points={"console_scripts": ["recorder_node = sat_sim.recorder_node:main", "satsim_run = sat_sim.launcher:main",
                                      "foxglove_bridge_node = sat_sim.foxglove_bridge_node:main",
                                      "tick_chain = sat_sim.tick_chain:main"]},
)
