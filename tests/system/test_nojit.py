"""The kernels are plain Python under NUMBA_DISABLE_JIT=1 and give the same numbers: the
compiled code is the code we read (STUMPY and PySDM run both legs). Covered: FASTSIM, the
right-hand side, the vehicle's run loop (tread and flange contact), both plane models' run
loop, the track kernels, the creep table's look-up, and every per-equation test of
tests/kernels/test_wheel_rail.py. Without the JIT a model sums each patch's grid (its creep
table would take hours to build in plain Python), so both legs build theirs that way."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

CHILD = r"""
import json
import numpy as np
from derail.kernels import layout as L
from derail.kernels.fastsim import creep_forces
from derail.kernels import trackside as tk
from derail.run.assembly import build_model, evaluate, static_equilibrium
from derail.vehicle.plane_models import build3, build9, simulate_plane
from derail.run.simulate import simulate
from derail.track.rail import RAIL_60KG

out = {}
out["creep"] = list(creep_forces(0, 0.006, 0.004, 1e5, 0.3, 8.2e10, 0.28, 2e-4, -3e-4, 0.4,
                                 10, 10))
m = build_model({"duration": 0.1, "solver": {"creep_forces": "grid"}})
y = np.zeros(L.N_STATE)
y[L.wheelset_dof(0, L.WS_Y)] = 0.002
y[L.N_DOF + L.wheelset_dof(0, L.WS_YAW)] = 0.01
dydt, work = evaluate(m, y, 0.0)
out["dydt"] = dydt.tolist()
out["P"] = work[:, L.W_P].tolist()
# the creep table's look-up (a small table: the model's is not built without the JIT)
from dataclasses import replace
from derail.contact.tabulated_creep import ratio_range
from derail.kernels import creep_table as ct
tab = np.zeros(ct.table_size(5, 3, 5, 2, 2))
for br in (0, 1):
    ct.build_branch(tab, br, 5, 3, 5, 2, *ratio_range(m.geo, br), 10, 10, 1, 6, True)
y[L.wheelset_dof(0, L.WS_Y)] = 0.0075  # a flange patch too
out["dydt_table"] = evaluate(replace(m, ctab=tab), y, 0.0)[0].tolist()
y[L.wheelset_dof(0, L.WS_Y)] = 0.002
# the run loop: tread contact, then a wheelset pushed into flange contact (fine steps)
m = static_equilibrium(m)
r = simulate({"duration": 0.01}, model=m)
out["run_tread"] = r.state[-1].tolist()
push = np.zeros(L.N_STATE)
push[L.wheelset_dof(0, L.WS_Y)] = 0.0075
r = simulate({"duration": 0.004}, model=m, initial=push)
out["run_flange"] = r.state[-1].tolist()
out["run_flange_contact"] = r.wheel["contact"][:, 1].tolist()
# both plane models on a short shaking
t = np.arange(0.0, 0.3, 1e-3)
ttab = np.zeros((L.N_TT, t.size))
ttab[L.TT_LAT] = 0.01 * np.sin(2 * np.pi * 2 * t)
ttab[L.TT_LAT_V] = 0.01 * 2 * np.pi * 2 * np.cos(2 * np.pi * 2 * t)
for name, build in (("p3", build3), ("p9", build9)):
    res = simulate_plane(build(m), ttab, 0.05)
    out[name] = np.concatenate([res["P"][-1], res["Q"][-1]]).tolist()
# the track kernels
p = RAIL_60KG.kernel_params()
out["track"] = [tk.anti_tilt(2e-3, 3e4, *p[[L.RP_K1R, L.RP_K2R, L.RP_B1R, L.RP_B2R, L.RP_AR]]),
                tk.rail_tilt(5e3, 3e4, p)[0], tk.guard_force(-0.04, -0.1, 0.03, 1e6, 1e3),
                tk.sample_uniform(ttab, L.TT_LAT, 0.0, 1e-3, 0.0123, L.EXTRAP_ZERO)]
print(json.dumps(out))
"""


def _env(disable):
    env = dict(os.environ)
    if disable:
        env["NUMBA_DISABLE_JIT"] = "1"
    return env


def _run(disable):
    out = subprocess.run([sys.executable, "-c", CHILD], env=_env(disable), check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.slow
def test_same_numbers_with_and_without_jit():
    jit, plain = _run(False), _run(True)
    np.testing.assert_allclose(plain["creep"], jit["creep"], rtol=1e-12)
    np.testing.assert_allclose(plain["P"], jit["P"], rtol=1e-12)
    np.testing.assert_allclose(plain["dydt"], jit["dydt"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(plain["dydt_table"], jit["dydt_table"], rtol=1e-9, atol=1e-9)
    assert 2 in jit["run_flange_contact"] or 3 in jit["run_flange_contact"]  # flange reached
    for key in ("run_tread", "run_flange", "p3", "p9", "track"):
        np.testing.assert_allclose(plain[key], jit[key], rtol=1e-9, atol=1e-12, err_msg=key)


def test_wheel_rail_equations_without_jit():
    """The per-equation tests pass on the plain-Python kernels too."""
    here = Path(__file__).resolve().parent
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           str(here.parent / "kernels" / "test_wheel_rail.py")], env=_env(True),
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-3000:]
