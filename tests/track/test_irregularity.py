"""Track irregularity: synthesis against its target spectrum, slopes, files."""

import math

import numpy as np
import pytest
from scipy import signal

from derail.errors import InputError
from derail.track.irregularity import (
    SPECTRA,
    make_irregularity,
    read_irregularity_csv,
    synthesize,
    target_psd,
)


@pytest.mark.parametrize("name", ["paper-lateral", "paper-vertical", "ore-low-alignment",
                                  "ore-high-vertical"])
def test_welch_psd_matches_target(name):
    """Welch PSD of a 20 km sample against the target, over the band (edges excluded):
    the median ratio within 10 %, every octave-band mean within 30 %."""
    dx = 0.1
    band = (2.0, 100.0)
    _, v, _ = synthesize(name, 20000.0, dx, band, seed=3)
    f, p = signal.welch(v, fs=1 / dx, nperseg=8192)
    sel = (f > 2.0 / band[1]) & (f < 0.5 / band[0])
    ratio = p[sel] / target_psd(name, f[sel])
    assert np.median(ratio) == pytest.approx(1.0, abs=0.10)
    edges = 2.0 / band[1] * 2.0 ** np.arange(0, 10)
    for lo, hi in zip(edges, edges[1:], strict=False):
        m = (f[sel] >= lo) & (f[sel] < hi)
        if m.sum() >= 3:
            assert np.mean(ratio[m]) == pytest.approx(1.0, abs=0.30), (lo, hi)


def test_rms_equals_band_integral():
    """Variance of the paper's A/f^3 spectrum over the band: (A/2)(f1^-2 - f2^-2)."""
    _, v, _ = synthesize("paper-lateral", 50000.0, 0.1, (2.0, 100.0), seed=1)
    var = 1e-9 / 2 * ((1 / 100.0) ** -2 - (1 / 2.0) ** -2)
    assert np.var(v) == pytest.approx(var, rel=0.05)


def test_ore_formula_value():
    """ORE B176 low alignment at W = 0.5 rad/m, by hand, converted to 1/m (x 2 pi)."""
    w = 0.5
    s_w = 2.119e-7 * 0.8246**2 / ((w**2 + 0.0206**2) * (w**2 + 0.8246**2))
    assert target_psd("ore-low-alignment", w / (2 * math.pi)) == pytest.approx(2 * math.pi * s_w)


def test_slope_is_the_derivative_and_seeds():
    x, v, s = synthesize("ore-low-vertical", 500.0, 0.02, (2.0, 100.0), seed=7)
    np.testing.assert_allclose(np.gradient(v, 0.02)[5:-5], s[5:-5], atol=2e-5)
    _, v2, _ = synthesize("ore-low-vertical", 500.0, 0.02, (2.0, 100.0), seed=7)
    _, v3, _ = synthesize("ore-low-vertical", 500.0, 0.02, (2.0, 100.0), seed=8)
    assert np.array_equal(v, v2) and not np.array_equal(v, v3)


def test_cross_level_splits_between_rails():
    irr = make_irregularity(20000.0, 0.1, vertical="ore-low-vertical",
                            cross_level="ore-low-cross-level", seed=2)
    diff = irr.vertical_left - irr.vertical_right
    f, p = signal.welch(diff, fs=10.0, nperseg=8192)
    sel = (f > 0.02) & (f < 0.25)
    assert np.median(p[sel] / target_psd("ore-low-cross-level", f[sel])) == pytest.approx(
        1.0, abs=0.1)
    x0, dx, table = irr.space_table()
    assert table.shape == (6, irr.lateral.size) and not np.any(table[0])


def test_bad_inputs(tmp_path):
    with pytest.raises(InputError, match="unknown spectrum"):
        target_psd("ore-medium-alignment", 0.1)
    with pytest.raises(InputError, match="dx"):
        synthesize("paper-lateral", 100.0, 1.0, (2.0, 100.0))
    assert len(SPECTRA) == 8
    p = tmp_path / "irr.csv"
    p.write_text("x_m,lateral_m,vertical_left_m,vertical_right_m\n0,0,0,0\n1,0,0,0\n1,0,0,0\n")
    with pytest.raises(InputError, match="x must increase") as exc:
        read_irregularity_csv(p)
    assert f"{p}:4:" in str(exc.value)


def test_read_irregularity_file(tmp_path):
    x = np.linspace(0, 100, 401)
    p = tmp_path / "irr.csv"
    rows = "\n".join(f"{a},{0.001 * math.sin(a / 10)},{0.0},{0.0}" for a in x)
    p.write_text("x_m,lateral_m,vertical_left_m,vertical_right_m\n" + rows + "\n")
    irr = read_irregularity_csv(p)
    assert irr.dx == pytest.approx(0.25)
    np.testing.assert_allclose(irr.lateral, 0.001 * np.sin(irr.x / 10), atol=1e-12)


def test_a_spectrum_that_is_no_name_is_refused_by_name():
    """A number where a spectrum's name goes is said as such (it was an AttributeError)."""
    with pytest.raises(InputError, match=r"is a name, one of paper-lateral.*got 1\.0"):
        target_psd(1.0, np.array([0.1]))
