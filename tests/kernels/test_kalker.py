"""Kalker's Table E3 as typed in derail.kernels.kalker, checked against the reference copy."""

import csv

import numpy as np
import pytest

from derail.kernels.kalker import kalker_coefficients


def _rows(reference_data):
    path = reference_data / "kalker_creep_coefficients_C11_C22_C23.csv"
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    return list(csv.DictReader(lines))


def test_table_nodes_match_the_reference_file(reference_data):
    for row in _rows(reference_data):
        g = float(row["g"])
        aob = g if row["case"] == "a_le_b" else 1.0 / g
        for nu in ("0", "0.25", "0.5"):
            c = kalker_coefficients(aob, float(nu))
            ref = [float(row[f"C{k}_nu{nu}"]) for k in ("11", "22", "23")]
            np.testing.assert_allclose(c, ref, rtol=1e-12, err_msg=f"a/b={aob}, nu={nu}")


def test_linear_in_g_between_nodes():
    # halfway between g = 0.5 and 0.6 (a < b), nu = 0: mean of the two rows
    c = kalker_coefficients(0.55, 0.0)
    np.testing.assert_allclose(c, [(2.88 + 2.98) / 2, (2.88 + 2.98) / 2, (0.827 + 0.930) / 2])


@pytest.mark.parametrize("nu", [0.0, 0.25, 0.5])
def test_asymptotes_join_the_table(nu):
    # Kalker's slender-ellipse asymptotes near g = 0.1 are within 10 % of the table row
    for below, above in ((0.0999, 0.1), (1 / 0.0999, 10.0)):
        lo = np.array(kalker_coefficients(below, nu))
        hi = np.array(kalker_coefficients(above, nu))
        assert np.all(np.abs(lo / hi - 1) < 0.10), (below, nu, lo, hi)


def test_circle_values_from_both_halves_agree():
    for nu in (0.0, 0.28, 0.5):
        np.testing.assert_allclose(kalker_coefficients(1.0, nu),
                                   kalker_coefficients(1.0 + 1e-12, nu), rtol=1e-9)
