"""Inputs that ended in "unexpected ..." (exit 1) end in one line naming the input at fault
and what would be valid, exit 2 (issue 40): a TOML nested thousands deep, a record window
that is not [start, end], an irregularity seed that is text, a pipe given as a record, a
trajectory file with a broken JSON attribute or a dataset of the wrong shape."""

import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pytest

RECORD = os.path.join(os.path.dirname(__file__), "..", "..", "data", "records", "kobe_kjma_rsn1106",
                      "RSN1106_KOBE_KJM000.AT2")


def _derail(*args):
    return subprocess.run([sys.executable, "-m", "derail.cli", *args], capture_output=True,
                          text=True, timeout=300)


def _one_line(done, *words):
    assert done.returncode == 2, done.stderr
    err = done.stderr.strip()
    assert "\n" not in err and "unexpected" not in err and "Traceback" not in err, err
    for w in words:
        assert w in err, (w, err)


@pytest.mark.parametrize("text, words", [
    ("a = " + "[" * 5000 + "]" * 5000 + "\n", ["nested too deeply"]),
    ('duration = 1\n[excitation.lateral]\ntype = "record"\nfile = "' + RECORD.replace("\\", "/")
     + '"\nwindow = "abc"\n', ["excitation.lateral.window", "[start, end]"]),
    ('duration = 1\n[irregularity]\nlateral = "paper-lateral"\nseed = "x"\n',
     ["irregularity.seed", "whole number"]),
    ('duration = 1\n[irregularity]\nlateral = "paper-lateral"\nband = [100, 2]\n',
     ["irregularity.band"]),
])
def test_scenario_files(tmp_path, text, words):
    sc = tmp_path / "s.toml"
    sc.write_text(text)
    _one_line(_derail("run", str(sc), "-o", str(tmp_path / "r.h5")), str(sc), *words)
    assert not (tmp_path / "r.h5").exists()


def test_a_pipe_or_a_folder_as_a_record(tmp_path):
    fifo = tmp_path / "r.AT2"
    os.mkfifo(fifo)
    _one_line(_derail("excitation", "--record", str(fifo), "-o", str(tmp_path / "x")),
              "not a regular file")
    _one_line(_derail("excitation", "--record", str(tmp_path), "-o", str(tmp_path / "x")),
              "is a folder")


@pytest.fixture(scope="module")
def trajectory(tmp_path_factory):
    from derail.run.simulate import simulate

    path = tmp_path_factory.mktemp("traj") / "good.h5"
    simulate("artificial_wave", duration_s=0.1).to_hdf5(path)
    return path


@pytest.mark.parametrize("damage, words", [
    (lambda h: h.attrs.__setitem__("info", "{broken"), ["damaged field"]),
    (lambda h: (h.__delitem__("wheel/P"), h.__setitem__("wheel/P", np.zeros((3, 2)))),
     ["wheel/P (3, 2)", "do not fit"]),
])
def test_damaged_trajectory_files(tmp_path, trajectory, damage, words):
    bad = tmp_path / "bad.h5"
    shutil.copyfile(trajectory, bad)
    with h5py.File(bad, "a") as h:
        damage(h)
    for cmd in (["export", str(bad), "--csv", str(tmp_path / "o.csv")],
                ["plot", str(bad), "-o", str(tmp_path / "o.png")]):
        _one_line(_derail(*cmd), str(bad), *words)
        assert not (tmp_path / "o.csv").exists() and not (tmp_path / "o.png").exists()


@pytest.mark.parametrize("name, kind", [("shinkansen", "wheel"), ("jis60", "rail")])
def test_a_profile_upside_down_is_refused(tmp_path, name, kind):
    """A wheel or rail profile with its z axis flipped ended in an IndexError deep inside the
    geometry: it is refused, saying why."""
    from derail.contact.profiles import PROFILE_DIR

    out = []
    for line in (PROFILE_DIR / f"{name}.csv").read_text().splitlines():
        if line and line[0] not in "#y" and "," in line:
            a, b = line.split(",")
            line = f"{a},{-float(b):.9f}"
        out.append(line)
    flipped = tmp_path / f"{name}_flipped.csv"
    flipped.write_text("\n".join(out) + "\n")
    _one_line(_derail("geometry", f"--{kind}", str(flipped), "--no-plot", "-o",
                      str(tmp_path / "g")), str(flipped), "flipped")


def test_a_record_sampled_every_picosecond_is_refused(tmp_path):
    """A CSV record at dt = 1e-12 s asked for 873 TiB and ended 'unexpected MemoryError'."""
    rec = tmp_path / "tiny.csv"
    rec.write_text("time_s,acc_m_s2\n" + "".join(f"{k * 1e-12:.3e},0.1\n" for k in range(20)))
    _one_line(_derail("excitation", "--record", str(rec), "--no-plot", "-o",
                      str(tmp_path / "x")), str(rec), "sampled every 1e-12 s")
