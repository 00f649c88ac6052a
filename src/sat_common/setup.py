from setuptools import find_packages, setup

package_name = "sat_common"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={"sat_common": ["data/*.xml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="satsim developers",
    maintainer_email="dev@satsim.invalid",
    description="Shared plumbing: parameter schemas, topic/QoS contract, sim time, random streams.",
    license="Apache-2.0",
    entry_points={"console_scripts": []},
)
