"""ament_python package for drill_twin; also installs with plain pip (no ROS needed)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "drill_twin"

setup(
    name=PACKAGE,
    version="0.1.0",
    description="Real-time digital twin of a drilling rig's drillstring, shipped as a ROS 2 node",
    license="Apache-2.0",
    python_requires=">=3.11",
    packages=find_packages(include=["drill_twin", "drill_twin.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("share/" + PACKAGE + "/config", glob("config/*.yaml")),
        ("share/" + PACKAGE + "/config/scenes", glob("config/scenes/*.yaml")),
        ("share/" + PACKAGE + "/launch", glob("launch/*.py")),
        ("share/" + PACKAGE + "/msg_defs/msg", glob("msg_defs/msg/*.msg")),
    ],
    # lower bounds: the versions this was tested with
    install_requires=[
        "numpy>=2.4.6",
        "numba>=0.68.1",
        "scipy>=1.17.1",
        "scikit-sundae>=1.2.0",
        "pyyaml>=6.0.4",
        "pint>=0.25.3",
        "matplotlib>=3.11.2",
        "tqdm>=4.70.1",
        "mcap>=1.6.0",
        "mcap-ros2-support>=0.6.0",
        "rosbags>=0.11.9",
        "cyclonedds>=11.0.1",
        "lasio>=0.32",
        "dlisio>=1.0.4",
        "asyncua>=2.1.0",
    ],
    extras_require={
        "test": ["pytest>=9.2", "torque-drag==0.1.1", "well-profile==0.8.1", "exudyn>=1.13.6", "dliswriter>=1.2.0"],
        "bench": ["exudyn>=1.13.6", "torque-drag==0.1.1", "well-profile==0.8.1"],
    },
    entry_points={
        "console_scripts": [
            "drill-twin = drill_twin.cli.main:main",
            "drill_twin_node = drill_twin.ros.node:main",
        ],
    },
)
