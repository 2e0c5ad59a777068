"""ament_python package tss_dynamics (see package.xml)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "tss_dynamics"

data_files = [
    ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
    ("share/" + PACKAGE, ["package.xml"]),
]
for folder in ("config",):
    files = sorted(glob(folder + "/*.*"))
    if files:
        data_files.append(("share/" + PACKAGE + "/" + folder, files))

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=data_files,
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="TSS simulator maintainers",
    maintainer_email="maintainers@tss-sim.org",
    description=open("package.xml").read().split("<description>")[1].split("</description>")[0],
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            "dynamics_node=tss_dynamics.dynamics_node:main",
            "winch_controller_node=tss_dynamics.winch_node:main",
        ],
    },
)
