"""Public creep-force calculator: validates, then calls the compiled kernel.

Units SI: semi-axes a (rolling direction) and b [m], normal force [N], shear modulus [Pa],
creepages xi, eta [-], spin phi [1/m]. Forces on the wheel, opposing the creepage (see
``derail.kernels.fastsim``).
"""

from __future__ import annotations

import dataclasses
import math

from derail.contact.materials import STEEL
from derail.errors import InputError, require_finite, require_nonnegative, require_positive
from derail.kernels.layout import CREEP_METHOD_NAMES, GRID_RULE_NAMES

#: base FASTSIM grid (strips across, elements along), from the convergence study in
#: docs/contact.md; the "elongated" rule lengthens its long axis on slender patches
DEFAULT_GRID = (10, 10)
#: strips across the short axis of a slender patch (elongated rule, the vehicle's default):
#: on the 70 deg flange case 6 strips (6 x 55 elements) are within 0.018 mu N of Kalker's exact
#: theory, 10 strips (10 x 92) within 0.012, at 2.8 times the cost (docs/contact.md)
DEFAULT_SLENDER = 6
METHODS = CREEP_METHOD_NAMES
#: the input ranges creep_force accepts: wheel/rail patches are 0.01 mm to 10 cm across;
#: creepages of 10 (1000 %) and spins of 1e6 1/m are far past full sliding, and beyond them the
#: flexibility scaling overflows; 10 MN is fifty times a heavy wheel load
MIN_SEMI_AXIS, MAX_SEMI_AXIS = 1e-5, 0.1
MAX_CREEPAGE = 10.0
MAX_SPIN = 1e6
MAX_NORMAL_FORCE = 1e7


@dataclasses.dataclass(frozen=True)
class CreepResult:
    Fx: float  # N, longitudinal creep force on the wheel
    Fy: float  # N, lateral creep force on the wheel (in the contact plane)
    Mz: float  # N m, spin moment about the contact normal
    adhesion_fraction: float  # share of the patch area in adhesion

    def as_json(self) -> dict:
        """The forces as ``derail creep --json`` prints them, with their units in the keys."""
        return {"Fx_N": self.Fx, "Fy_N": self.Fy, "Mz_Nm": self.Mz,
                "adhesion_fraction": self.adhesion_fraction}


def parse_grid(text) -> tuple[int, int]:
    """'10' or '10x12' (strips x elements) -> (ny, nx)."""
    if isinstance(text, tuple):
        ny, nx = text
    else:
        parts = str(text).lower().replace("*", "x").split("x")
        try:
            vals = [int(p) for p in parts]
        except ValueError:
            raise InputError(f"grid must be N or NYxNX with integers, got {text!r}") from None
        if len(vals) == 1:
            vals = vals * 2
        if len(vals) != 2:
            raise InputError(f"grid must be N or NYxNX, got {text!r}")
        ny, nx = vals
    for v in (ny, nx):
        if not 1 <= int(v) <= 1000:
            raise InputError(f"grid sizes must be between 1 and 1000, got {text!r}")
    return int(ny), int(nx)


def creep_force(a_m, b_m, normal_force_n, mu, *, xi=0.0, eta=0.0, phi=0.0,
                shear_modulus=STEEL.shear_modulus, poisson=STEEL.poisson, method="fastsim",
                grid=None, grid_rule=None, slender=None) -> CreepResult:
    """Creep forces on one elliptic contact patch (Kalker's simplified theory).

    Parameters
    ----------
    a_m, b_m : float
        Semi-axes of the patch [m], along and across the rolling direction (Kalker's a, b).
    normal_force_n : float
        Normal force [N].
    mu : float
        Friction coefficient [1].
    xi, eta, phi : float
        Longitudinal and lateral creepage [1], spin [1/m].
    shear_modulus, poisson : float
        The steel's G [Pa] and Poisson's ratio.
    method : str
        "fastsim" (blended flexibilities, the default), the paper's variant, the classic
        three-flexibility FASTSIM, or linear theory.
    grid : str or int, optional
        The FASTSIM grid ("10x12"); None: the vehicle's default, lengthened along an
        elongated patch (``grid_rule`` "elongated"); a given grid is used as it is
        (``grid_rule`` "fixed") unless ``grid_rule`` says otherwise.
    slender : int, optional
        Strips across a slender patch's short axis under the elongated rule.

    Returns
    -------
    CreepResult
        ``Fx``, ``Fy`` [N], ``Mz`` [N m] on the wheel and the share of the patch in
        adhesion.

    Raises
    ------
    InputError
        A value out of range (named, with the expected range).

    Examples
    --------
    >>> from derail import creep_force
    >>> f = creep_force(0.006, 0.004, 1e5, 0.3, xi=1e-3)
    >>> bool(f.Fx < 0.0 and 0.0 < f.adhesion_fraction <= 1.0)
    True
    """
    a = require_positive("semi-axis a", a_m, "m")
    b = require_positive("semi-axis b", b_m, "m")
    for name, v in (("a", a), ("b", b)):
        if not MIN_SEMI_AXIS <= v <= MAX_SEMI_AXIS:
            raise InputError(f"semi-axis {name} must be between {MIN_SEMI_AXIS:g} and "
                             f"{MAX_SEMI_AXIS:g} m (a few mm = 0.00x m), got {v:g}")
    normal_force = require_nonnegative("normal force", normal_force_n, "N")
    mu = require_nonnegative("friction coefficient mu", mu, "")
    shear_modulus = require_positive("shear modulus", shear_modulus, "Pa")
    poisson = float(poisson)
    if not 0.0 <= poisson <= 0.5:
        raise InputError(f"Poisson's ratio must be in [0, 0.5], got {poisson}")
    xi = require_finite("xi", xi, "")
    eta = require_finite("eta", eta, "")
    phi = require_finite("phi", phi, "1/m")
    if max(abs(xi), abs(eta)) > MAX_CREEPAGE or abs(phi) > MAX_SPIN:
        raise InputError(f"creepages must satisfy |xi|, |eta| <= {MAX_CREEPAGE:g} and |phi| <= "
                         f"{MAX_SPIN:g} 1/m (full sliding is reached long before), got "
                         f"xi={xi:g}, eta={eta:g}, phi={phi:g}")
    if normal_force > MAX_NORMAL_FORCE:
        raise InputError(f"normal force must be at most {MAX_NORMAL_FORCE:g} N, got "
                         f"{normal_force:g}")
    if method not in METHODS:
        raise InputError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    rule = grid_rule or ("elongated" if grid is None else "fixed")
    if rule not in GRID_RULE_NAMES:
        raise InputError(f"grid rule must be one of {', '.join(GRID_RULE_NAMES)}, got {rule!r}")
    ny, nx = parse_grid(DEFAULT_GRID if grid is None else grid)
    from derail.kernels.fastsim import creep_forces, patch_grid

    if slender is None:
        slender = DEFAULT_SLENDER if grid is None else 0
    nx, ny = patch_grid(a, b, nx, ny, GRID_RULE_NAMES.index(rule), int(slender))
    fx, fy, mz, adh = creep_forces(METHODS.index(method), a, b, normal_force, mu, shear_modulus,
                                   poisson, xi, eta, phi, nx, ny)
    if method != "linear" and math.hypot(fx, fy) > mu * normal_force * (1.0 + 1e-9) + 1e-12:
        raise ArithmeticError("creep force exceeds the friction bound: kernel fault")
    return CreepResult(fx, fy, mz, adh)
