from setuptools import find_packages, setup

package_name = "stereo_planner"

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
    description="Stereo-imaging maneuver planner (paper B) and the planner node.",
    license="Apache-2.0",
    entry_points={"console_scripts": ["planner_node = stereo_planner.planner_node:main"]},
)
