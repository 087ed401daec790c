"""Track motion in time: readers, integration, the artificial wave, kernel sampling."""

import math

import numpy as np
import pytest

from derail.constants import GRAVITY
from derail.errors import InputError
from derail.kernels.layout import EXTRAP_HOLD, EXTRAP_ZERO
from derail.kernels.trackside import sample_uniform
from derail.track import excitation as ex

KOBE = "kobe_kjma_rsn1106/RSN1106_KOBE_KJM000.AT2"


def test_at2_reader_kobe(records):
    """PEER's record facts: 7500 points, dt 0.02 s, PGA 0.834 g (reference-data README)."""
    r = ex.read_at2(records / KOBE)
    assert r.npts == 7500 and r.dt == 0.02
    assert r.pga / GRAVITY == pytest.approx(0.834, abs=5e-4)


def test_kobe_displacement_returns_and_peaks_near_peer(records):
    """Integrated displacement starts and ends at rest and peaks within 25 % of PEER's
    PGD of 21.1 cm for this component."""
    th = ex.process_record(ex.read_at2(records / KOBE))
    assert th.disp[0] == 0.0 and th.vel[0] == 0.0
    assert abs(th.disp[-1]) < 1e-3 and abs(th.vel[-1]) < 1e-3
    assert th.summary()["pgd_m"] == pytest.approx(0.211, rel=0.25)
    # processing keeps the acceleration: PGA within 1 %
    assert th.summary()["pga_m_s2"] == pytest.approx(0.834 * GRAVITY, rel=0.01)


def test_window_and_scaling(records):
    r = ex.read_at2(records / KOBE)
    th = ex.process_record(r, window=(2.0, 22.0), scale_pga=3.0)
    assert th.disp.size == 1001
    assert th.summary()["pga_m_s2"] == pytest.approx(3.0)
    th = ex.process_record(r, scale_pgd=0.05)
    assert th.summary()["pgd_m"] == pytest.approx(0.05)
    with pytest.raises(InputError, match="not both"):
        ex.process_record(r, scale_pga=1.0, scale_pgd=0.1)


def test_artificial_wave_shape():
    a, f = 0.08, 1.5
    th = ex.artificial_wave(a, f, dt=1e-4, t_start=1.0)
    t = th.time
    i0 = int(round(1.0 / 1e-4))
    i1 = int(round((1.0 + 5 / f) / 1e-4))
    for i in (i0, i1):  # zero displacement and velocity at both ends
        assert abs(th.disp[i]) < 1e-8 and abs(th.vel[i]) < 2e-4  # within one sample of the ends
    assert np.all(th.disp[:i0] == 0) and np.all(th.disp[i1 + 1:] == 0)
    # envelope A sin(pi f tau / 5) peaks at A after 2.5 periods; |y| peaks at 2.25 and 2.75
    # periods at about A sin(0.45 pi) (a little more: the envelope still rises there)
    k = int(np.argmax(np.abs(th.disp)))
    assert (t[k] - 1.0) * f == pytest.approx(2.25, abs=0.01) or (
        (t[k] - 1.0) * f == pytest.approx(2.75, abs=0.01))
    assert a * math.sin(0.45 * math.pi) <= np.max(np.abs(th.disp)) <= 0.99 * a
    env = a * np.sin(math.pi * f * (t[i0:i1] - 1.0) / 5)
    assert (t[i0 + int(np.argmax(env))] - 1.0) * f == pytest.approx(2.5, abs=1e-3)
    # the analytic derivatives are the derivatives
    np.testing.assert_allclose(np.gradient(th.disp[i0:i1], 1e-4), th.vel[i0:i1], atol=2e-4)
    np.testing.assert_allclose(np.gradient(th.vel[i0:i1], 1e-4), th.acc[i0:i1], atol=2e-2)


def test_sine():
    th = ex.sine(0.01, 2.0, 1.0, 1e-3)
    assert th.disp[125] == pytest.approx(0.01)  # quarter period
    assert th.summary()["pga_m_s2"] == pytest.approx(0.01 * (4 * math.pi) ** 2, rel=1e-6)


def _write(tmp_path, text, name="rec.AT2"):
    p = tmp_path / name
    p.write_text(text)
    return p


AT2_HEAD = ("PEER NGA STRONG MOTION DATABASE RECORD\nTest, station, 0\n"
            "ACCELERATION TIME SERIES IN UNITS OF G\n")


@pytest.mark.parametrize("body, message, line", [
    ("NPTS=   10, DT= .010 SEC\n 0.1 0.2 0.3 0.4 0.5\n 0.6 0.7\n", "truncated", 6),
    ("NPTS=    5, DT= .010 SEC\n 0.1 0.2 0.3 0.4 0.5\n 0.6 0.7\n", "7 values", 4),
    ("NPTS=    5, DT= .010 SEC\n 0.1 0.2 abc 0.4 0.5\n", "not a number", 5),
    ("NPTS=    5, DT= 0.0 SEC\n 0.1 0.2 0.3 0.4 0.5\n", "DT must be a finite number > 0", 4),
    ("NPTS=    5, DT= 1e999 SEC\n 0.1 0.2 0.3 0.4 0.5\n", "DT must be a finite number", 4),
    ("NPTS=    5, DT= .010 SEC\n 0.1 0.2 nan 0.4 0.5\n", "not a finite number: 'nan'", 5),
    ("NPTS=    5, DT= -.01 SEC\n 0.1 0.2 0.3 0.4 0.5\n", "DT", 4),
    ("5 points at 0.01 s\n 0.1 0.2 0.3 0.4 0.5\n", "NPTS", 4),
])
def test_bad_at2_files_name_file_and_line(tmp_path, body, message, line):
    p = _write(tmp_path, AT2_HEAD + body)
    with pytest.raises(InputError, match=message) as exc:
        ex.read_at2(p)
    assert f"{p}:{line}:" in str(exc.value)


def test_truncated_copy_of_kobe(tmp_path, records):
    lines = (records / KOBE).read_text().splitlines()
    p = _write(tmp_path, "\n".join(lines[:800]) + "\n", "cut.AT2")
    with pytest.raises(InputError, match="truncated") as exc:
        ex.read_record(p)
    assert str(p) in str(exc.value)


def test_knet_reader(tmp_path):
    counts = np.array([100, 120, 80, 100, 140, 60, 100, 100, 110, 90, 100, 100])
    text = ("Origin Time       1995/01/17 05:46:00\nStation Code      TEST01\n"
            "Sampling Freq(Hz) 100Hz\nDuration Time(s)  0.12\nDir.              N-S\n"
            "Scale Factor      7845(gal)/8223790\nMax. Acc. (gal)   1.0\nMemo.\n"
            + "\n".join(" ".join(str(c) for c in counts[i:i + 8])
                        for i in range(0, counts.size, 8)) + "\n")
    r = ex.read_knet(_write(tmp_path, text, "TEST01.NS"))
    scale = 7845 / 8223790 * 0.01
    assert r.dt == pytest.approx(0.01) and r.component == "N-S"
    np.testing.assert_allclose(r.acc, (counts - counts.mean()) * scale, atol=1e-15)


def test_knet_numbers_are_finite(tmp_path):
    """Every number a record file holds is finite (issue 49): 'nan' and 'inf' read as
    numbers, a scale factor of 1e999 as infinity."""
    head = ("Sampling Freq(Hz) 100Hz\nDir.              N-S\n"
            "Scale Factor      7845(gal)/8223790\nMemo.\n")
    p = _write(tmp_path, head + " ".join(["100"] * 11 + ["inf"]) + "\n", "T.NS")
    with pytest.raises(InputError, match="not a finite number: 'inf'"):
        ex.read_knet(p)
    p = _write(tmp_path, head.replace("7845(gal)", "1e999(gal)") + " ".join(["100"] * 12)
               + "\n", "U.NS")
    with pytest.raises(InputError, match="scale factor must be a finite number"):
        ex.read_knet(p)


def test_csv_record(tmp_path):
    t = np.arange(50) * 0.01
    p = _write(tmp_path, "time_s,acc_g\n" + "\n".join(f"{a},{0.1 * math.sin(a)}" for a in t),
               "r.csv")
    r = ex.read_record(p)
    assert r.dt == pytest.approx(0.01) and r.pga == pytest.approx(0.1 * math.sin(0.49) * GRAVITY)
    bad = _write(tmp_path, "time_s,acc_g\n0,0\n0.01,0\n0.03,0\n" + "\n".join(
        f"{0.03 + 0.01 * k},0" for k in range(1, 12)), "bad.csv")
    with pytest.raises(InputError, match="not uniform"):
        ex.read_record(bad)


def test_time_table_and_kernel_sampling():
    th = ex.artificial_wave(0.05, 2.0, dt=1e-3, duration=4.0)
    t0, dt, table = ex.time_table(th, None, 1e-3, 5.0)
    assert table.shape == (4, 5001) and np.all(table[2:] == 0)
    for t in (0.0, 0.7371, 1.25, 3.9999):
        assert sample_uniform(table, 0, t0, dt, t, EXTRAP_ZERO) == pytest.approx(
            np.interp(t, th.time, th.disp), abs=1e-9)
    assert sample_uniform(table, 0, t0, dt, 99.0, EXTRAP_HOLD) == table[0, -1]
    assert sample_uniform(table, 1, t0, dt, 99.0, EXTRAP_ZERO) == 0.0
    assert sample_uniform(table, 0, t0, dt, -1.0, EXTRAP_ZERO) == 0.0


# the default car's wheelsets: 2.5 m wheelbase, 17.5 m truck centres (data/vehicles/shinkansen.toml)
OFFSETS = [0.0, 2.5, 17.5, 20.0]


def test_passage_delays_by_hand():
    """A wave at 100 m/s from the front reaches the wheelset 20 m behind 0.2 s later; from the
    rear, the front one 0.2 s after the last; none or infinite is uniform shaking."""
    assert ex.passage_delays(OFFSETS, 100.0) == pytest.approx([0.0, 0.025, 0.175, 0.2])
    assert ex.passage_delays(OFFSETS, -100.0) == pytest.approx([0.2, 0.175, 0.025, 0.0])
    assert not ex.passage_delays(OFFSETS, None).any()
    assert not ex.passage_delays(OFFSETS, math.inf).any()
    assert not ex.passage_delays(OFFSETS, -math.inf).any()


@pytest.mark.parametrize("bad", [0.0, 0, math.nan, True, "fast", [300.0]])
def test_passage_delays_refuse_what_is_no_velocity(bad):
    with pytest.raises(InputError, match="excitation.apparent_velocity must be a number of m/s"):
        ex.passage_delays(OFFSETS, bad)


def test_a_wave_slower_than_any_seismic_wave_is_said():
    from derail.errors import PlausibilityWarning

    with pytest.warns(PlausibilityWarning, match="apparent_velocity = 20"):
        ex.passage_delays(OFFSETS, 20.0)
