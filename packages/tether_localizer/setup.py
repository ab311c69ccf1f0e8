"""Metadata of the ``tether-localizer`` distribution (ROS package ``tether_localizer``, ament_python).

All metadata is here, not in ``pyproject.toml`` (which only names the build backend), so that pip
and colcon read the same thing: colcon runs this file to identify the package and, with
``--symlink-install``, runs it from the build folder where only ``setup.py``, ``setup.cfg``, the
Python package and the data files are linked. ``python_requires`` is a plain string here: from a
``[project]`` table setuptools makes it a ``SpecifierSet``, which colcon-python-setup-py cannot read.
Console scripts go to ``lib/tether_localizer/`` in a colcon install (``setup.cfg``), to ``bin/`` with pip.
"""
from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "tether_localizer"
HERE = Path(__file__).resolve().parent  # the source folder, also when run through a symlink

setup(
    name="tether-localizer",
    version="0.1.0",
    description="Tether-based UAV localization in the reel frame: straight, published catenary and general catenary estimators.",
    long_description=(HERE / "README.md").read_text(encoding="utf-8"),
    long_description_content_type="text/markdown",
    license="Apache-2.0",
    python_requires=">=3.11",
    packages=find_packages(where=str(HERE), include=[PACKAGE, PACKAGE + ".*"]),
    install_requires=[
        "numpy>=2.0",
        "marsupial-core",  # transforms and the /tether/state layout
        "marsupial-ros",  # the node's main() and diagnostics
        "ugv-carrier",  # the node composes the reel-frame estimate with odometry (ugv_carrier.composition)
        "ros-jazzy-rclpy",
        "ros-jazzy-common-interfaces",
        "ros-jazzy-rmw-fastrtps-cpp",
    ],
    extras_require={"test": ["pytest>=8"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    entry_points={"console_scripts": [
        "marsupial-tether-localizer = tether_localizer.node:main",
    ]},
    zip_safe=False,
)
