"""colcon's view of the top-level ``marsupial`` distribution (ROS package ``marsupial``, ament_python).

pip installs the top level from the repository root (``pyproject.toml``, the single source of its
metadata). colcon needs a package folder of its own: a ``package.xml`` at the root would hide the
other packages from colcon's crawl, so the package is this ``src/`` folder, whose Python package is
``marsupial/``. Its name, version, dependencies and console scripts are read from the root
``pyproject.toml`` here, never restated. ``python_requires`` is passed as a plain string: from a
``[project]`` table setuptools makes it a ``SpecifierSet``, which colcon-python-setup-py cannot read.
Console scripts go to ``lib/marsupial/`` in a colcon install (``setup.cfg``).
"""
import tomllib
from pathlib import Path

from setuptools import find_packages, setup

HERE = Path(__file__).resolve().parent  # src/, also when colcon runs this file through a symlink
PROJECT = tomllib.loads((HERE.parent / "pyproject.toml").read_text(encoding="utf-8"))["project"]
TOOL = tomllib.loads((HERE.parent / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]

setup(
    name=PROJECT["name"],
    version=PROJECT["version"],
    description=PROJECT["description"],
    license=PROJECT["license"]["text"],
    python_requires=str(PROJECT["requires-python"]),
    packages=find_packages(where=str(HERE), include=["marsupial", "marsupial.*"]),
    package_data=TOOL.get("package-data", {}),
    install_requires=list(PROJECT["dependencies"]),
    extras_require={k: list(v) for k, v in PROJECT.get("optional-dependencies", {}).items()},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/marsupial"]),
        ("share/marsupial", ["package.xml"]),
    ],
    entry_points={"console_scripts": [f"{k} = {v}" for k, v in PROJECT.get("scripts", {}).items()]},
    zip_safe=False,
)
