"""Materials (derail.contact.materials): steel's shear modulus from E and nu, and a material
file that lacks a unit or a source refused naming it."""

import pytest

from derail.contact.materials import STEEL, Material
from derail.errors import InputError


def test_steel_shear_modulus_is_e_over_2_1_plus_nu():
    assert STEEL.shear_modulus == pytest.approx(STEEL.youngs_modulus / (2 * (1 + STEEL.poisson)))
    assert 200e9 <= STEEL.youngs_modulus <= 215e9 and 0.25 <= STEEL.poisson <= 0.31


@pytest.mark.parametrize("e, nu, says", [(0.0, 0.3, "Young's modulus"),
                                         (2e11, 0.5, "Poisson's ratio")])
def test_a_material_out_of_range_is_refused(e, nu, says):
    with pytest.raises(InputError, match=says):
        Material(youngs_modulus=e, poisson=nu)
