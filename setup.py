"""Package mapping that pyproject.toml cannot express on its own.

planners/, baselines/ and worlds/ sit at the top of the repository (docs/architecture.md,
"Layout") but install as crowdnav_bench.planners, crowdnav_bench.baselines and
crowdnav_bench.worlds, so site-packages never receives generic top-level names such as
``planners``. The README's set-up installs the checkout editable (``pip install -e .``): its
finder maps the same three names onto these folders, so the working tree runs from any
directory; ``pip install .`` copies them into the wheel (.ci/plain_install_check).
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
