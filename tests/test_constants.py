"""The package's constants, each defined once."""

from pathlib import Path

import derail
from derail.constants import GRAVITY


def test_gravity_is_the_conventional_value():
    assert GRAVITY == 9.80665  # 3rd CGPM (1901), ISO 80000-3


def test_no_module_types_gravity_again():
    """Gravity was typed in three modules (the excitation, the vehicle, the figures); one
    value for all."""
    package = Path(derail.__file__).parent
    again = [str(p.relative_to(package)) for p in package.rglob("*.py")
             if p.name != "constants.py" and "9.80665" in p.read_text()]
    assert not again, again
