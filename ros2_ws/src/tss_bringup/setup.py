"""ament_python package tss_bringup (see package.xml)."""
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "tss_bringup"

data_files = [
    ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
    ("share/" + PACKAGE, ["package.xml"]),
]
for folder in ("launch", "config", "viewers"):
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
            "recorder_node=tss_bringup.recorder_node:main",
            "live_view=tss_bringup.live_view:main",
            "sweep=tss_bringup.sweep_cli:main",
            "converge=tss_bringup.analysis.converge:main",
            "compare=tss_bringup.analysis.model_compare:main",
        ],
    },
)
