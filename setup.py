"""ament_python package definition of flutter_ros (solver_core library + ROS 2 nodes)."""
import glob
import os

from setuptools import find_packages, setup

PACKAGE = "flutter_ros"


def _shipped_files():
    """data_files entries installing config/ (wings, params files) and data/ (the bundled table,
    Nastran reference data) into share/flutter_ros/, keeping sub-folders
    (solver_core.resources finds them there)."""
    entries = {}
    for path in sorted(glob.glob("config/**/*", recursive=True) + glob.glob("data/**/*", recursive=True)):
        if os.path.isfile(path):
            target = os.path.join("share", PACKAGE, os.path.dirname(path))
            entries.setdefault(target, []).append(path)
    return sorted(entries.items())


setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=["solver_core", "solver_core.*", "flutter_ros", "flutter_ros.*"]),
    package_data={"solver_core": ["py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ] + _shipped_files(),
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="flutter_ros maintainers",
    maintainer_email="flutter-ros@example.org",
    description="Supersonic flutter prediction and live flutter-margin monitoring for ROS 2",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "flutter-core = solver_core.cli:main",
            "precompute = flutter_ros.precompute_node:main",
            "monitor = flutter_ros.monitor_node:main",
            "ch10_bridge = flutter_ros.ch10_bridge_node:main",
            "flutter-replay = flutter_ros.replay:main",
        ],
    },
)
