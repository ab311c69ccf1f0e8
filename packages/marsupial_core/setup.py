"""Metadata of the ``marsupial-core`` distribution (ROS package ``marsupial_core``, ament_python).

All metadata is here, not in ``pyproject.toml`` (which only names the build backend), so that pip
and colcon read the same thing: colcon runs this file to identify the package and, with
``--symlink-install``, runs it from the build folder where only ``setup.py``, ``setup.cfg``, the
Python package and the data files are linked. ``python_requires`` is a plain string here: from a
``[project]`` table setuptools makes it a ``SpecifierSet``, which colcon-python-setup-py cannot read.
Console scripts go to ``lib/marsupial_core/`` in a colcon install (``setup.cfg``), to ``bin/`` with pip.
"""
from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "marsupial_core"
HERE = Path(__file__).resolve().parent  # the source folder, also when run through a symlink

setup(
    name="marsupial-core",
    version="0.1.0",
    description="The ground floor of marsupial: rigid transforms, frame and point conventions, the world format, the tether reading and its /tether/state codec, field-named validators.",
    long_description=(HERE / "README.md").read_text(encoding="utf-8"),
    long_description_content_type="text/markdown",
    license="Apache-2.0",
    python_requires=">=3.11",
    packages=find_packages(where=str(HERE), include=[PACKAGE, PACKAGE + ".*"]),
    package_data={"marsupial_core": ["worlds/*.yaml"]},
    install_requires=[
        "numpy>=2.0",
        "pyyaml>=6",
    ],
    # distributed.py imports dask lazily: the core works without it
    extras_require={"test": ["pytest>=8"], "distributed": ["dask[distributed]>=2024.8"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    zip_safe=False,
)
