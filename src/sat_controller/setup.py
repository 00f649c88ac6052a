from setuptools import find_packages, setup

package_name = "sat_controller"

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
    description="Magnetorquer control laws (B-dot detumbling) and the controller node.",
    license="Apache-2.0",
    entry_points={"console_scripts": ["controller_node = sat_controller.controller_node:main"]},
)
