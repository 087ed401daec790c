"""Elastic constants of the contacting bodies, as data (``data/materials/NAME.toml``, each
value with its unit and source). Hertz, the geometry tables and FASTSIM read the same values:
a model takes E and nu from its geometry tables' set-up and derives G from them."""

from __future__ import annotations

import dataclasses
import functools
import math

from derail._data import DATA
from derail.errors import InputError
from derail.io import read_toml

MATERIAL_DIR = DATA / "materials"
_FIELDS = {"youngs_modulus": "Pa", "poisson": "1"}


@dataclasses.dataclass(frozen=True)
class Material:
    youngs_modulus: float   # Pa
    poisson: float          # 1
    name: str = ""

    def __post_init__(self):
        if not (self.youngs_modulus > 0 and math.isfinite(self.youngs_modulus)):
            raise InputError(f"Young's modulus must be a finite number > 0 Pa, got "
                             f"{self.youngs_modulus!r}")
        if not 0.0 <= self.poisson < 0.5:
            raise InputError(f"Poisson's ratio must be in [0, 0.5), got {self.poisson!r}")

    @property
    def shear_modulus(self) -> float:
        """G = E / (2 (1 + nu)) [Pa]."""
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson))


@functools.cache
def load_material(name: str = "steel") -> Material:
    """A material by name from data/materials, validated (unit and source for every value)."""
    path = MATERIAL_DIR / f"{name}.toml"
    doc = read_toml(path, "no such material file")
    sec = doc.get(name)
    if not isinstance(sec, dict):
        raise InputError(f"missing section [{name}]", path=str(path))
    vals = {}
    for key, unit in _FIELDS.items():
        entry = sec.get(key)
        if not isinstance(entry, dict) or entry.get("unit") != unit or not entry.get("source"):
            raise InputError(f"{name}.{key} needs {{ value, unit = \"{unit}\", source }}",
                             path=str(path))
        vals[key] = float(entry["value"])
    return Material(name=name, **vals)


#: wheel and rail steel (data/materials/steel.toml)
STEEL = load_material("steel")
