"""The wheel carries the project's models/ and diagrams/ inside the package
(tjhic_drake/_data/), so that a non-editable install runs from any folder:
tjhic_drake.models.data_dir finds them there, or in the source tree (an editable
install, a checkout). Everything else is in pyproject.toml."""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent


class BuildPyWithData(build_py):
    """build_py, then models/ and diagrams/ copied into the built package."""

    def run(self):
        super().run()
        if self.editable_mode:          # an editable install reads the source tree
            return
        for name in ("models", "diagrams"):
            shutil.copytree(ROOT / name, Path(self.build_lib) / "tjhic_drake" / "_data" / name,
                            dirs_exist_ok=True,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))


setup(cmdclass={"build_py": BuildPyWithData})
