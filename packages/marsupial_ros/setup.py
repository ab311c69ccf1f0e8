"""colcon / ament_python entry point; all metadata lives in pyproject.toml."""
from setuptools import setup

setup(
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/marsupial_ros"]),
        ("share/marsupial_ros", ["package.xml"]),
    ],
)
