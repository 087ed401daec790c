"""Sweeps and files that never keep a wrong number: Ctrl-C in every engine, SIGKILL, resume
only of the same inputs, no silent overwrite, strict JSON, and one-line errors for bad input."""

import json
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from derail.cli import app
from derail.contact.creep import creep_force
from derail.errors import InputError
from derail.studies.curves import curve_file
from derail.studies.curves import limit_curve as lc
from derail.studies.curves.curve_options import CurveOptions

from ..studies.curves.test_limit_curve import _strip

runner = CliRunner()
# a small curve that still takes several seconds (its 1 Hz runs are long), so that a signal
# a few seconds in lands in the middle of it
CURVE_ARGS = ["--frequencies", "1.0,2.5,3.0", "--tol", "0.05", "--amp-max", "0.2"]


def _cli_opts():
    """The CurveOptions the CLI builds from CURVE_ARGS (same key, same numbers)."""
    return CurveOptions(frequencies=[1.0, 2.5, 3.0], tol_m=0.05, amp_max_m=0.2,
                           scenario={"vehicle": {"name": "shinkansen"},
                                     "track": {"wheel": "shinkansen", "rail": "jis60"}})


def _comparable(points):
    """Comparable content of points (wall times differ between runs)."""
    return _strip(points)


@pytest.fixture(scope="module")
def reference():
    """The uninterrupted curve (in this process, one thread)."""
    return _comparable(lc.limit_curve(_cli_opts(), workers=1))


def _derail(*args):
    return [sys.executable, "-m", "derail.cli", *args]


def _default_sigint():
    """A child of a shell's background job starts with SIGINT ignored: restore it."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _children(pid):
    """Process ids whose parent is ``pid`` (Linux /proc)."""
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                if int((d / "stat").read_text().rsplit(")", 1)[1].split()[1]) == pid:
                    out.append(int(d.name))
            except (OSError, ValueError, IndexError):
                pass
    return out


@pytest.mark.slow
@pytest.mark.parametrize("after", [0.0, 1.0])
def test_sigint_while_the_local_cluster_starts_is_clean(tmp_path, after):
    """Ctrl-C while the local Dask cluster is starting (``after`` s from its first worker
    process): exit 130, one line, no traceback from distributed's exit hook, nothing
    written."""
    out = tmp_path / "curve"
    proc = subprocess.Popen(_derail("limit-curve", *CURVE_ARGS, "--scheduler", "local",
                                    "--out", str(out)), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=_default_sigint)
    t0 = time.time()
    while not _children(proc.pid):
        assert proc.poll() is None and time.time() - t0 < 120, "no cluster process started"
        time.sleep(0.02)
    time.sleep(after)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert "Traceback" not in stderr and "interrupted" in stderr, stderr
    assert not (out / "limit_curve.h5").exists()


@pytest.mark.parametrize("engine", [["--workers", "1"], ["--workers", "2"],
                                    ["--scheduler", "local"]], ids=["1 thread", "2 threads",
                                                                    "dask"])
@pytest.mark.slow
def test_sigint_keeps_only_finished_points_and_resumes_exactly(tmp_path, reference, engine):
    out = tmp_path / "curve"
    cmd = _derail("limit-curve", *CURVE_ARGS, *engine, "--out", str(out))
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint)
    path = out / "limit_curve.h5"
    # a few seconds in, or at once when the first point is in the file: either way while
    # points are still to come (the whole curve takes less than that on a fast machine)
    deadline = time.time() + random.Random(" ".join(engine)).uniform(2.5, 4.5)
    while time.time() < deadline and not path.exists() and proc.poll() is None:
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, (proc.returncode, stderr)
    assert "interrupted" in stderr and "Traceback" not in stderr
    if path.exists():
        assert str(path) in stderr
        kept = _comparable(curve_file.read_curve(path)["points"])
        assert len(kept) < len(reference)
        assert all(p in reference for p in kept)  # never a point of an interrupted run
    else:
        assert "nothing written" in stderr
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300,
                          preexec_fn=_default_sigint)
    assert done.returncode == 0, done.stderr
    assert _comparable(curve_file.read_curve(path)["points"]) == reference


@pytest.mark.slow
def test_sigkill_leaves_a_valid_file_with_every_finished_point(tmp_path, reference):
    out = tmp_path / "curve"
    path = out / "limit_curve.h5"
    proc = subprocess.Popen(_derail("limit-curve", *CURVE_ARGS, "--workers", "2", "--out",
                                    str(out)), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    t0 = time.time()
    while not path.exists() and proc.poll() is None and time.time() - t0 < 120:
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    assert path.exists()
    kept = _comparable(curve_file.read_curve(path)["points"])
    assert 1 <= len(kept) and all(p in reference for p in kept)
    assert not list(out.glob("*.tmp"))  # no half-written file left behind


def _one_frequency(vehicle):
    return CurveOptions(frequencies=[3.0], tol_m=0.1, amp_max_m=0.2, check_monotonic=False,
                           scenario={"vehicle": {"name": str(vehicle)}})


def test_changed_vehicle_file_is_detected(tmp_path):
    from derail.vehicle.parameters import VEHICLE_DIR

    veh = tmp_path / "car.toml"
    text = (VEHICLE_DIR / "shinkansen.toml").read_text()
    veh.write_text(text)
    path = tmp_path / "c.h5"
    lc.limit_curve(_one_frequency(veh), path, workers=1)
    assert len(lc.limit_curve(_one_frequency(veh), path, workers=1)) == 1  # resumes
    changed = text.replace("value = 41750.0", "value = 42000.0")  # inside its range
    assert changed != text
    veh.write_text(changed)
    with pytest.raises(InputError, match="vehicle file changed.*`fresh=True`"):
        lc.limit_curve(_one_frequency(veh), path, workers=1)
    with pytest.raises(InputError, match=r"options changed \(`tol_m`\)"):
        opts = _one_frequency(veh)
        opts.tol_m = 0.05
        lc.limit_curve(opts, path, workers=1)
    fresh = lc.limit_curve(_one_frequency(veh), path, workers=1, fresh=True)
    assert len(fresh) == 1


def test_corrupt_result_file_gets_a_one_line_error(tmp_path):
    out = tmp_path / "curve"
    out.mkdir()
    (out / "limit_curve.h5").write_bytes(b"not hdf5 at all")
    res = runner.invoke(app, ["limit-curve", *CURVE_ARGS, "--out", str(out)])
    assert res.exit_code == 2
    err = res.stderr.strip()
    assert "limit_curve.h5" in err and "--overwrite" in err and "\n" not in err
    assert (out / "limit_curve.h5").read_bytes() == b"not hdf5 at all"  # not replaced


def test_quick_has_its_own_folder_and_outputs_are_not_overwritten(tmp_path):
    from derail.cli import limit_curve as cli

    assert cli.QUICK_CURVE_OUT != cli.DEFAULT_CURVE_OUT
    target = tmp_path / "run.h5"
    target.write_text("mine")
    res = runner.invoke(app, ["run", "data/scenarios/artificial_wave.toml", "-o", str(target),
                              "--duration", "0.1"])
    assert res.exit_code == 2 and "--overwrite" in res.stderr
    assert target.read_text() == "mine"
    res = runner.invoke(app, ["run", "data/scenarios/artificial_wave.toml", "-o", str(target),
                              "--duration", "0.1", "--overwrite", "--no-plot", "--quiet"])
    assert res.exit_code == 0, res.output
    fig = tmp_path / "fig.png"
    fig.write_text("mine")
    res = runner.invoke(app, ["plot", str(target), "-o", str(fig)])
    assert res.exit_code == 2 and "--overwrite" in res.stderr and fig.read_text() == "mine"
    assert oct(target.stat().st_mode & 0o777) != oct(0o600)  # not left private by mkstemp


def _scenario(tmp_path, amplitude):
    p = tmp_path / "s.toml"
    p.write_text(f'duration = 0.2\n[excitation.lateral]\ntype = "sine"\n'
                 f"amplitude = {amplitude}\nfrequency = 1.0\n")
    return str(p)


def _cut_profile(tmp_path):
    from derail.contact.profiles import PROFILE_DIR

    lines = (PROFILE_DIR / "jis60.csv").read_text().splitlines()
    p = tmp_path / "cut.csv"
    p.write_text("\n".join(lines[: int(0.8 * len(lines))]) + "\n")  # cut at a line end
    return str(p)


def _no_wheel_p(tmp_path):
    from derail.run.simulate import simulate

    p = tmp_path / "t.h5"
    simulate({"duration": 0.01}).to_hdf5(p)
    with h5py.File(p, "a") as h:
        del h["wheel/P"]
    return str(p)


BAD = [
    (["creep", "--a", "0.006", "--b", "1e-120", "--normal-force", "1e5"], "semi-axis b"),
    (["creep", "--a", "0.006", "--b", "0.004", "--normal-force", "1e5", "--xi", "1e296"],
     "creepages"),
    (["limit-curve", "--grid", "a,b"], "--grid"),
    (["limit-curve", "--scheduler", "foo"], "--scheduler"),
    (["limit-curve", "--compare", "MISSING.h5"], "no such limit-curve file"),
    (["limit-curve", "--amp-max", "inf"], "--amp-max"),
    (["limit-curve", "--vertical-ratio", "nan"], "--vertical-ratio"),
    (["limit-curve", "--vertical-ratio", "-1"], "--vertical-ratio"),
    (["limit-curve", "--workers", "0"], "--workers"),
    (["limit-curve", "--speed-kmh", "2000"], "--speed-kmh"),
    (["excitation", "--amplitude", "nan"], "amplitude"),
    (["excitation", "--amplitude", "inf"], "amplitude"),
    (["rail", "--wheel-mass", "-1"], "--wheel-mass"),
    (["rail", "--wheel-mass", "nan"], "--wheel-mass"),
    (["mounting", "--mus", "a,b"], "--mus"),
    (["run", "SCENARIO_ABC"], "amplitude must be a finite number"),
    (["run", "SCENARIO_TRUE"], "amplitude must be a finite number"),
    (["geometry", "--rail", "CUT_PROFILE"], "points"),
    (["plot", "NO_WHEEL_P"], "wheel/P"),
    (["plot", "MISSING.h5"], "no such file"),
    (["run", "data/scenarios/artificial_wave.toml", "--duration", "-1"], "--duration"),
]


@pytest.mark.parametrize("args, words", BAD, ids=[" ".join(a[:3]) for a, _ in BAD])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, args, words):
    subs = {"SCENARIO_ABC": lambda: _scenario(tmp_path, '"abc"'),
            "SCENARIO_TRUE": lambda: _scenario(tmp_path, "true"),
            "CUT_PROFILE": lambda: _cut_profile(tmp_path),
            "NO_WHEEL_P": lambda: _no_wheel_p(tmp_path)}
    args = [subs[a]() if a in subs else a for a in args]
    out = tmp_path / "out"
    if args[0] in ("limit-curve", "excitation", "mounting", "geometry"):
        args += ["--out", str(out)]
    if args[0] == "run":
        args += ["-o", str(out / "run.h5")]
    before = set(tmp_path.rglob("*"))
    res = runner.invoke(app, args)
    assert res.exit_code == 2, res.output
    err = res.stderr.strip()
    assert err.startswith("error:") and words in err and "\n" not in err, err
    assert "Traceback" not in res.output
    assert not out.exists() and set(tmp_path.rglob("*")) == before


def test_json_is_strict():
    res = runner.invoke(app, ["rail", "--json"])
    assert res.exit_code == 0
    doc = json.loads(res.stdout, parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
    assert doc["k_rz_prime_N_m"] is None and doc["non_finite"]["k_rz_prime_N_m"] == "inf"


@pytest.mark.slow
def test_unexpected_errors_are_one_line_with_a_debug_hint(tmp_path):
    bad = tmp_path / "x.h5"
    with h5py.File(bad, "w") as h:  # a trajectory file whose parameters lack what plot needs
        h.attrs["format"] = "derail trajectory"
        for k, v in (("status", 0), ("derailed", False), ("derail_mode", ""),
                     ("derail_time_s", 0.0), ("derail_wheel", -1), ("message", ""),
                     ("info", "{}"), ("scenario", "{}"), ("parameters", "{}")):
            h.attrs[k] = v
        # datasets of the right shapes (a damaged shape is a one-line InputError now)
        h["time"] = np.zeros(3)
        h["state"] = np.zeros((3, 78))
        h["static_state"] = np.zeros(78)
        h["static_wheel_load"] = np.zeros(8)
        for k in ("P", "Q", "Tx", "T", "y_wr", "lift", "contact", "Q_guard", "Q_wheel",
                  "gamma"):
            h[f"wheel/{k}"] = np.zeros((3, 8))
    done = subprocess.run(_derail("plot", str(bad)), capture_output=True, text=True)
    assert done.returncode != 0 and "Traceback" not in done.stderr
    assert "--debug" in done.stderr and len(done.stderr.strip().splitlines()) == 1


def test_creep_force_refuses_or_is_finite_and_bounded():
    """Over 1e5 random states spanning realistic and extreme sizes, loads and creepages, the
    public creep_force either refuses (InputError) or returns finite forces with |T| <= mu N."""
    rng = np.random.default_rng(7)
    n = 100_000
    a = 10 ** rng.uniform(-5.5, -0.8, n)
    b = a / 10 ** rng.uniform(-1.3, 1.3, n)
    fn = 10 ** rng.uniform(-3, 7.5, n)
    mu = rng.uniform(0.0, 1.0, n)
    xi, eta = (10 ** rng.uniform(-9, 1.5, n) * rng.choice([-1, 1], n) for _ in range(2))
    phi = 10 ** rng.uniform(-6, 6.5, n) * rng.choice([-1, 1], n)
    methods = rng.choice(["fastsim", "paper", "fastsim-classic"], n)
    refused = 0
    for k in range(n):
        try:
            r = creep_force(a[k], b[k], fn[k], mu[k], xi=xi[k], eta=eta[k], phi=phi[k],
                            method=methods[k], grid=4)
        except InputError:
            refused += 1
            continue
        assert np.isfinite([r.Fx, r.Fy, r.Mz]).all(), k
        assert np.hypot(r.Fx, r.Fy) <= mu[k] * fn[k] * (1 + 1e-9) + 1e-12, k
    assert 0 < refused < n  # the ranges reach past what is accepted, and inside it
