"""Profiles: generators against the standards' data, readers, validation errors."""

import math

import numpy as np
import pytest

from derail.contact.profiles import (
    PROFILE_DIR,
    load_profile,
    read_csv_profile,
    read_simpack_profile,
    write_csv_profile,
)
from derail.contact.shapes import GENERATORS, s1002_radius_offset, shinkansen, uic60
from derail.errors import InputError


def _simpack_points(path):
    pts, on = [], False
    for line in path.read_text().splitlines():
        s = line.strip()
        if s.startswith("point.begin"):
            on = True
            continue
        if s.startswith("point.end"):
            break
        if on and s and not s.startswith("!"):
            pts.append([float(v) for v in s.split()[:2]])
    return np.array(pts)


def test_s1002_generator_vs_manchester_wheel(reference_data):
    """Our S1002 definition reproduces the Manchester benchmark wheel to 1e-4 mm
    (the .prw holds S = -y, F = z)."""
    p = _simpack_points(reference_data / "MBench_S1002_v3.prw")
    err = np.abs(s1002_radius_offset(-p[:, 0]) - p[:, 1])
    assert err.max() < 1e-4


def test_s1002_standard_facts():
    """EN 13715 facts: flange height 28 mm at S = -55 mm, flank angle 70 deg, F(0) = 0."""
    assert s1002_radius_offset(np.array([0.0]))[0] == pytest.approx(0.0, abs=1e-12)
    assert s1002_radius_offset(np.array([-55.0]))[0] == pytest.approx(28.0, abs=1e-9)
    s = np.array([-39.5, -38.6])
    f = s1002_radius_offset(s)
    assert math.degrees(math.atan(-(f[1] - f[0]) / (s[1] - s[0]))) == pytest.approx(70.0, abs=0.01)


def test_uic60_generator_vs_manchester_rail(reference_data):
    """Our UIC60 head, canted 1:40, lies within 0.06 mm of the Manchester benchmark rail
    (already canted) after a rigid shift."""
    from scipy.optimize import minimize

    p = _simpack_points(reference_data / "MBench_UIC60_v3.prr")
    ym, zm = p[:, 0], -p[:, 1]
    y, z = uic60(0.02)
    th = math.atan(1 / 40)
    yr, zr = y * math.cos(th) - z * math.sin(th), y * math.sin(th) + z * math.cos(th)
    sel = (ym > -30) & (ym < 25)

    def err(s):
        return np.sum((np.interp(ym[sel] - s[0], yr, zr) + s[1] - zm[sel]) ** 2)

    s = minimize(err, [ym[np.argmax(zm)] - yr[np.argmax(zr)], 0.0], method="Nelder-Mead",
                 options={"xatol": 1e-7, "fatol": 1e-14}).x
    dist = [np.min(np.hypot(yr + s[0] - a, zr + s[1] - b)) for a, b in zip(ym, zm, strict=True)]
    assert max(dist) < 0.06


def test_shinkansen_assumptions_hold():
    y, z = shinkansen()
    assert z.min() == pytest.approx(-30.0, abs=1e-6)  # flange height
    slope = np.degrees(np.arctan(np.diff(z) / np.diff(y)))
    assert slope.max() == pytest.approx(70.0, abs=0.01)  # flank angle
    tread = (y > 5) & (y < 55)
    assert np.allclose(np.diff(z[tread]) / np.diff(y[tread]), 1 / 40)  # 1/40 cone
    s20 = -33.0 - 10.0 / math.tan(math.radians(70.0))  # on the flank line through (-33, 10)
    assert np.interp(s20, y, z) == pytest.approx(-20.0, abs=1e-4)


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_shipped_profiles_are_the_generated_ones(name):
    p = load_profile(name)
    y, z = GENERATORS[name]()
    assert (PROFILE_DIR / f"{name}.csv").exists()
    np.testing.assert_allclose(p.y * 1e3, y, atol=1e-8)
    np.testing.assert_allclose(p.z * 1e3, z, atol=1e-8)


def test_csv_round_trip(tmp_path):
    y, z = shinkansen(0.5)
    path = tmp_path / "w.csv"
    write_csv_profile(path, "w", "wheel", y, z, "test", {"flange_back_mm": -65})
    p = read_csv_profile(path)
    assert p.kind == "wheel" and p.flange_back == pytest.approx(-0.065)
    np.testing.assert_allclose(p.y, y * 1e-3)


def test_simpack_readers(reference_data):
    w = read_simpack_profile(reference_data / "MBench_S1002_v3.prw")
    r = read_simpack_profile(reference_data / "MBench_UIC60_v3.prr")
    assert w.kind == "wheel" and r.kind == "rail" and r.inclined
    # mirrored to our convention: flange on the inner side (y < 0), hanging below
    assert w.y[np.argmin(w.z)] == pytest.approx(-0.055, abs=5e-4)
    assert w.z.min() == pytest.approx(-0.028, abs=1e-5)


def _write(tmp_path, body, name="bad.csv"):
    path = tmp_path / name
    path.write_text(body)
    return path


GOOD_HEAD = "# kind: rail\n# units: mm\ny_mm,z_mm\n"


def _rail_lines(n=40):
    y = np.linspace(-36, 36, n)
    return [f"{a:.4f},{-(a * a) / 100:.4f}" for a in y]


@pytest.mark.parametrize("mutate, message, line", [
    (lambda ls: ls[:5] + ["1.0,nan"] + ls[5:], "not finite", 9),
    (lambda ls: ls[:5] + ["abc,1.0"] + ls[5:], "not a number", 9),
    (lambda ls: ls[:5] + [ls[3]] + ls[5:], "increase strictly", 9),
    (lambda ls: ls[:10], "at least 20 points", None),
    (lambda ls: [f"{float(a.split(',')[0]) / 1000},{float(a.split(',')[1]) / 1000}"
                 for a in ls], "look like metres", None),
])
def test_malformed_profile_errors_name_file_and_line(tmp_path, mutate, message, line):
    path = _write(tmp_path, GOOD_HEAD + "\n".join(mutate(_rail_lines())) + "\n")
    with pytest.raises(InputError, match=message) as exc:
        read_csv_profile(path)
    assert str(path) in str(exc.value)
    if line is not None:
        assert f":{line}:" in str(exc.value)


def test_truncated_simpack_file(tmp_path, reference_data):
    text = (reference_data / "MBench_UIC60_v3.prr").read_text()
    path = _write(tmp_path, text[: len(text) // 2], "cut.prr")
    with pytest.raises(InputError, match="truncated"):
        read_simpack_profile(path)


def test_wrong_kind_and_missing_file(tmp_path):
    with pytest.raises(InputError, match="rail profile"):
        load_profile("uic60", "wheel")
    with pytest.raises(InputError, match="no such profile file"):
        load_profile(tmp_path / "nope.csv")
