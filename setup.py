"""Package mapping that pyproject.toml cannot express on its own.

planners/, baselines/ and worlds/ sit at the top of the repository (DESIGN.md section 2) but
install as crowdnav_bench.planners, crowdnav_bench.baselines and crowdnav_bench.worlds, so
site-packages never receives generic top-level names such as ``planners``.
"""

from setuptools import find_packages, setup

MAPPED = {
    "crowdnav_bench": "crowdnav_bench",
    "crowdnav_bench.planners": "planners",
    "crowdnav_bench.baselines": "baselines",
    "crowdnav_bench.worlds": "worlds",
}


def _packages() -> list[str]:
    names = []
    for package, folder in MAPPED.items():
        names.append(package)
        names += [f"{package}.{sub}" for sub in find_packages(folder)]
    return names


setup(packages=_packages(), package_dir=MAPPED)
