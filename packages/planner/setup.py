"""Metadata of the ``tether-planner`` distribution (ROS package ``tether_planner``, ament_python).

All metadata is here, not in ``pyproject.toml`` (which only names the build backend), so that pip
and colcon read the same thing: colcon runs this file to identify the package and, with
``--symlink-install``, runs it from the build folder where only ``setup.py``, ``setup.cfg``, the
Python package and the data files are linked. ``python_requires`` is a plain string here: from a
``[project]`` table setuptools makes it a ``SpecifierSet``, which colcon-python-setup-py cannot read.
Console scripts go to ``lib/tether_planner/`` in a colcon install (``setup.cfg``), to ``bin/`` with pip.
"""
from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "tether_planner"
HERE = Path(__file__).resolve().parent  # the source folder, also when run through a symlink

setup(
    name="tether-planner",
    version="0.1.0",
    description="Tether-aware OMPL planning for a UAV and a UGV-UAV marsupial team, with benchmarking.",
    long_description=(HERE / "README.md").read_text(encoding="utf-8"),
    long_description_content_type="text/markdown",
    license="Apache-2.0",
    python_requires=">=3.11",
    packages=find_packages(where=str(HERE), include=[PACKAGE, PACKAGE + ".*"]),
    install_requires=[
        "marsupial-core",  # the world format and the built-in worlds
        "numpy>=2.0",
        "ompl>=2.0,<3",
        "pyyaml>=6",
        "matplotlib>=3.8",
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
        "marsupial-planner = tether_planner.node:main",
    ]},
    zip_safe=False,
)
