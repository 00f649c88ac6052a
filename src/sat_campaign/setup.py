from setuptools import find_packages, setup

package_name = "sat_campaign"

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
    description="Accuracy campaigns of paper A: error budget (method steps 1-4, eq. (12)) and Monte Carlo on the pitch model and the three-axis simulation, batched and distributed on Dask.",
    license="Apache-2.0",
)
