"""The package list for setuptools: every package under derail/ as found on disk, plus the two
that pyproject.toml maps from the top level (data/ is derail.data, docs/ is derail.docs), which
a search under derail/ cannot see. Everything else is in pyproject.toml."""

from setuptools import find_packages, setup

setup(packages=find_packages(include=["derail", "derail.*"]) + ["derail.data", "derail.docs"])
