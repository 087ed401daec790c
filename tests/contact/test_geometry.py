"""Contact geometry tables: signs, symmetry, analytic anchors, cross-checks, cache, look-up."""

import math

import h5py
import numpy as np
import pytest

from derail.contact.geometry import BRANCHES, FIELDS, TrackSetup, build_tables, contact_tables
from derail.contact.shapes import s1002_radius_offset
from derail.errors import InputError
from derail.kernels import geometry_table as gt
from derail.kernels import layout as L

# S1002 facts (EN 13715): flange back at S = -70 mm, flank line F = -AE - BE S (section E)
AE, BE = 93.576667419, 2.747477419


@pytest.fixture(scope="module")
def s1002_uic60():
    return contact_tables(TrackSetup(wheel="s1002", rail="uic60"))


def test_centred_state(s1002_uic60):
    t = s1002_uic60
    i = int(np.argmin(np.abs(t.y_wr)))
    tread = t.branches["tread"]
    assert t.y_wr[i] == pytest.approx(0.0, abs=1e-12)
    assert tread["height"][i] == pytest.approx(0.0, abs=1e-12)
    assert abs(tread["delta_r"][i]) < 5e-4  # contact close to the taping line
    # rolling-radius difference of a wheelset: zero when centred and odd in y
    y = np.linspace(-0.004, 0.004, 17)
    dr = t.rolling_radius_difference(y)
    np.testing.assert_allclose(dr, -dr[::-1], atol=1e-15)
    assert t.rolling_radius_difference(0.0) == 0.0


def test_delta_r_has_the_right_sign(s1002_uic60):
    """Outward (toward the flange) the wheel rolls on a larger radius, inward on a smaller."""
    t = s1002_uic60
    dr = t.rigid("delta_r")
    assert np.interp(0.004, t.y_wr, dr) > np.interp(0.0, t.y_wr, dr) > np.interp(
        -0.004, t.y_wr, dr)
    assert np.interp(0.02, t.y_wr, dr) > 0.015  # on the flange


def test_flange_take_over_vs_brute_force(s1002_uic60):
    """S1002 / UIC60 1:40, 1435 / 1360 mm: y_J against a brute-force search written from the
    definitions alone (S1002 sections evaluated directly, the canted UIC60 head sampled every
    5 um, the wheel lowered onto the rail by the largest vertical overlap). Both must see the
    rigid contact jump onto the 70 deg flank (S1002 section E, S < -38.43 mm) at the same
    y_wr."""
    from derail.contact.shapes import uic60

    th = math.atan(0.025)
    y, z = uic60(0.005)
    yr, zr = y * math.cos(th) - z * math.sin(th), y * math.sin(th) + z * math.cos(th)
    top = np.argmax(zr)
    inner = np.arange(top + 1)
    depth = zr[top] - 14.0
    k = inner[np.flatnonzero(zr[inner] >= depth)[0]]
    y_gauge = yr[k - 1] + (depth - zr[k - 1]) * (yr[k] - yr[k - 1]) / (zr[k] - zr[k - 1])
    y_off = (680.0 + 70.0) - (717.5 - y_gauge)  # taping line in the rail frame [mm]
    s = np.arange(-69.0, 60.0, 0.005)
    zw = -s1002_radius_offset(s)
    y_j_brute = None
    for y_wr in np.arange(6.0, 7.0, 0.005):
        d = np.interp(y_off + y_wr + s, yr, zr, left=-1e9, right=-1e9) - zw
        if s[np.argmax(d)] < -38.0:
            y_j_brute = y_wr
            break
    assert y_j_brute is not None
    assert s1002_uic60.y_jump * 1e3 == pytest.approx(y_j_brute, abs=0.02)
    i = int(np.searchsorted(s1002_uic60.y_wr, s1002_uic60.y_jump)) + 1
    assert math.degrees(s1002_uic60.branches["flange"]["gamma"][i]) == pytest.approx(70.0, abs=0.5)


def _flange_clearance(height_mm):
    """Flangeway clearance at a flange height: (gauge - back-to-back)/2 minus the S1002 flange
    thickness at that height, measured from the flange back S = -70 mm to the flank line."""
    s = -(height_mm + AE) / BE
    return (1435.0 - 1360.0) / 2.0 - (s + 70.0)


def test_flange_take_over_bracketed_by_flangeway_clearance(s1002_uic60):
    """The flank meets the rail where the gauge corner's slope is 70 deg: above the gauge point
    (14 mm below the crown, where the head is steeper) and below 10 mm. So y_J lies between the
    flangeway clearances at 10 mm and at 14 mm flange height."""
    y_j = s1002_uic60.y_jump * 1e3
    assert _flange_clearance(10.0) < y_j < _flange_clearance(14.0)


def test_flange_tip_over_crown(s1002_uic60):
    """y_tip: the flange tip (S = -55 mm, the wheel's lowest point) above the rail's highest
    point; the rigid height there is the flange height 28 mm less the centred contact's F."""
    t = s1002_uic60
    m = t.meta
    y_top = 0.3 * math.sin(math.atan(0.025))  # R300 crown canted 1:40 about its top
    assert m["y_rail_top_m"] == pytest.approx(y_top, abs=1e-7)
    expected = (m["y_rail_top_m"] - m["y_gauge_point_m"]) + (1.435 - 1.360) / 2 - 0.070 + 0.055
    assert t.y_tip == pytest.approx(expected, abs=2e-5)
    i0 = int(np.argmin(np.abs(t.y_wr)))
    f_centre = s1002_radius_offset(np.array([t.branches["tread"]["y_cw"][i0] * 1e3]))[0]
    z_centre = t.branches["tread"]["z_cr"][i0] * 1e3
    z_top = 300.0 * (1.0 - math.cos(math.atan(0.025)))
    assert t.height_tip * 1e3 == pytest.approx(28.0 + z_top - z_centre - f_centre, abs=0.01)


def test_flange_angle_is_the_s1002_flank(s1002_uic60):
    assert math.degrees(s1002_uic60.flange_angle) == pytest.approx(
        math.degrees(math.atan(BE)), abs=0.05)


def test_manchester_rail_gives_the_same_geometry(reference_data):
    """The Manchester benchmark UIC60 (pre-canted .prr) and our generated UIC60 canted 1:40
    give the same flange take-over and tip positions."""
    ours = contact_tables(TrackSetup(wheel="s1002", rail="uic60"))
    theirs = contact_tables(TrackSetup(wheel="s1002",
                                       rail=str(reference_data / "MBench_UIC60_v3.prr"),
                                       inclination=0.0))
    assert theirs.y_jump == pytest.approx(ours.y_jump, abs=1e-4)
    assert theirs.y_tip == pytest.approx(ours.y_tip, abs=1e-4)
    assert theirs.flange_angle == pytest.approx(ours.flange_angle, abs=1e-3)


def test_conical_wheel_conicity_is_its_cone():
    """The Shinkansen wheel's 1/40 cone on JIS 60 (1:40): equivalent conicity 1/40 at small
    amplitude, contact on the cone."""
    t = contact_tables(TrackSetup(wheel="shinkansen", rail="jis60", wheel_radius=0.43))
    assert t.equivalent_conicity(0.003) == pytest.approx(1 / 40, rel=1e-3)
    assert math.degrees(t.flange_angle) == pytest.approx(70.0, abs=0.05)


def test_cache_hits_and_keys(tmp_path, monkeypatch):
    monkeypatch.setenv("DERAIL_CACHE_DIR", str(tmp_path))
    s = TrackSetup(wheel="s1002", rail="uic60", step=5e-5)
    a = contact_tables(s)
    files = list(tmp_path.glob("geometry-*.h5"))
    assert len(files) == 1
    b = contact_tables(s)  # from the file
    for br in BRANCHES:
        for f in FIELDS:
            np.testing.assert_array_equal(a.branches[br][f], b.branches[br][f])
    contact_tables(TrackSetup(wheel="s1002", rail="uic60", step=5e-5, inclination=0.05))
    assert len(list(tmp_path.glob("geometry-*.h5"))) == 2
    with h5py.File(files[0]) as h:  # readable with h5py alone, units attached
        assert h["tread/gamma"].attrs["units"] == "rad"


def test_kernel_lookup_matches_interp(s1002_uic60):
    t = s1002_uic60
    arr = t.kernel_array()
    assert arr.shape == (2, L.N_FIELDS, t.y_wr.size)
    assert FIELDS.index("height") == L.FIELD_HEIGHT and FIELDS.index("valid") == L.FIELD_VALID
    for y in (-0.0123, 0.0, 0.00517, 0.031):
        i, w, status = gt.table_position(y, t.y_wr[0], t.step, t.y_wr.size)
        assert status == L.TABLE_OK
        v = gt.table_value(arr, L.BRANCH_FLANGE, L.FIELD_GAMMA, i, w)
        assert v == pytest.approx(t.interp("flange", "gamma", y), abs=1e-12)
    assert gt.table_position(1.0, t.y_wr[0], t.step, t.y_wr.size)[2] == L.TABLE_ABOVE
    assert gt.table_position(math.nan, t.y_wr[0], t.step, t.y_wr.size)[2] == L.TABLE_BELOW


@pytest.mark.parametrize("field, value, message", [
    ("inclination", 1 / 40.0 * 100, "slope"),
    ("gauge", 1435.0, "metres"),
    ("back_to_back", 1.5, "back-to-back"),
    ("wheel_radius", -0.46, "wheel radius"),
])
def test_bad_setup(field, value, message):
    with pytest.raises(InputError, match=message):
        build_tables(TrackSetup(wheel="s1002", rail="uic60", **{field: value}))
