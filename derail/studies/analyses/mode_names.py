"""How ``derail modes`` names a mode (docs/limit-curves.md states the rule): the body with
the largest share of the mode's kinetic energy and its dominant motion; the car body's sway by
its roll centre (lower / upper sway); a wheelset mode kinematic only near Klingel's
frequency; and, where a name repeats, what the mode moves with or how the like bodies move
(``distinct_names``)."""

from __future__ import annotations

import math

import numpy as np

from derail.kernels import layout as L

#: a wheelset mode with at least this share of its energy in both sway and yaw may be
#: kinematic (Klingel's free wheelset has 4 % in yaw: yaw 2 pi / wavelength per metre of sway)
KINEMATIC = 0.01
#: ... if its frequency is within this factor of Klingel's (either way); the kinematic mode of
#: a wheelset in a bogie shifts from Klingel's frequency with its guidance stiffness, and the
#: bogie's own kinematic mode is lower still (Wickens), but a mode at 8 times it is not one
KINEMATIC_BAND = 2.0

#: the groups of DOFs shares are reported for (and names are made from)
GROUPS = (tuple(f"wheelset{j + 1}" for j in range(L.N_WHEELSET))
          + tuple(f"truck{k + 1}" for k in range(L.N_TRUCK)) + ("body", "rails"))
MOTION = {"y": "sway", "z": "bounce", "roll": "roll", "pitch": "pitch", "yaw": "yaw"}


def _group_of(dof: int) -> tuple:
    """(group name, motion) of a DOF slot."""
    if dof >= L.RAIL0:
        return "rails", "y"
    if dof >= L.CB0:
        return "body", L.TR_Q_NAMES[dof - L.CB0]
    if dof >= L.TR0:
        k, q = divmod(dof - L.TR0, L.TR_NQ)
        return f"truck{k + 1}", L.TR_Q_NAMES[q]
    j, q = divmod(dof - L.WS0, L.WS_NQ)
    return f"wheelset{j + 1}", L.WS_Q_NAMES[q]


def mode_name(share: dict, motion: dict, shape: np.ndarray, frequency_hz: float = math.nan,
              klingel_hz: float = math.nan) -> str:
    """A name by the rule of the module docstring: ``share`` {group: energy share},
    ``motion`` {(group, motion): share}, the mode's ``shape`` (N_DOF complex), its damped
    frequency and Klingel's frequency at its speed [Hz] (a wheelset mode is kinematic only
    near it)."""
    group = max(share, key=share.get)
    moves = {mo: v for (g, mo), v in motion.items() if g == group}
    if group == "body":
        lateral = moves.get("y", 0.0) + moves.get("roll", 0.0)
        if lateral >= max(moves.get(k, 0.0) for k in ("z", "pitch", "yaw")):
            y = shape[L.CB0 + L.CB_Y]
            phi = shape[L.CB0 + L.CB_ROLL]
            if abs(phi) < 1e-12:
                return "car-body sway"
            centre = (y / phi).real  # roll centre above the CG [m]
            return "upper sway" if centre > 0.0 else "lower sway"
        return {"z": "car-body bounce", "pitch": "car-body pitch",
                "yaw": "car-body yaw"}[max(("z", "pitch", "yaw"), key=lambda k: moves.get(k, 0))]
    top = max(moves, key=moves.get)
    if group == "rails":
        return "rail sway"
    kind = group.rstrip("0123456789")
    others = [g for g in share if g.startswith(kind) and g != group]
    together = any(share[g] > 0.3 * share[group] for g in others)
    if kind == "wheelset":
        near = (math.isfinite(frequency_hz) and math.isfinite(klingel_hz) and klingel_hz > 0
                and 1.0 / KINEMATIC_BAND <= frequency_hz / klingel_hz <= KINEMATIC_BAND)
        if (near and top in ("y", "yaw")
                and min(moves.get("y", 0.0), moves.get("yaw", 0.0)) > KINEMATIC):
            what = "wheelset kinematic (hunting)"
        else:
            what = f"wheelset {MOTION[top]}"
        return what + ("" if together else f" {group[-1]}")
    what = f"bogie {MOTION[top]}"
    return what + ("" if together else f" {group[-1]}")


#: a coupled group's share of a mode's energy that names it beside the mode's own body
COUPLED = 0.2


def _coordinate(shape, group: str, motion: str) -> complex:
    """A mode's complex amplitude of one group's motion ("truck1", "y")."""
    return shape[next(d for d in range(L.N_DOF) if _group_of(d) == (group, motion))]


def _signs(shape, kind: str, motion: str) -> str:
    """The like bodies' (bogies', wheelsets') ``motion`` in a mode, front first, against the
    first that moves: "+" with it, "-" against it, "0" still (below a tenth of the largest):
    "(+ + - -)"."""
    n = L.N_TRUCK if kind == "truck" else L.N_WHEELSET
    q = [_coordinate(shape, f"{kind}{j + 1}", motion) for j in range(n)]
    big = max(abs(v) for v in q)
    ref = next(v for v in q if abs(v) >= 0.1 * big)
    out = []
    for v in q:
        if abs(v) < 0.1 * big:
            out.append("0")
        else:
            out.append("+" if (v * np.conj(ref)).real >= 0.0 else "-")
    return "(" + " ".join(out) + ")"


def distinct_names(names, shares, motions, shapes) -> list:
    """Names that tell the modes apart (issue 48): where a name repeats, a car-body mode says
    what it moves with (the bogies in phase or out of phase, the body's yaw), a bogie or
    wheelset mode how its like bodies move, front first ("wheelset sway (+ + - -)": the
    front bogie's wheelsets against the rear one's; "0": still); a name still repeated takes
    its order by frequency (the first stays plain)."""
    from collections import Counter

    def base(name):  # a bogie's or wheelset's mode without the number of the one that moves
        head, _, last = name.rpartition(" ")
        return head if name.startswith(("bogie ", "wheelset ")) and last.isdigit() else name

    count = Counter(base(n) for n in names)
    out = list(names)
    for m, name in enumerate(names):
        b = base(name)
        if count[b] < 2:
            continue
        sh, mo, shape = shares[m], motions[m], shapes[m]
        if b in ("upper sway", "lower sway", "car-body sway"):
            body = max(sh.get("body", 0.0), 1e-30)
            if sh.get("truck1", 0.0) + sh.get("truck2", 0.0) >= COUPLED:
                phase = _signs(shape, "truck", "y")
                out[m] = (f"{b}, bogies in phase" if phase == "(+ +)" else
                          f"{b}, bogies out of phase" if phase == "(+ -)" else f"{b}, bogies "
                          + phase)
            elif mo.get(("body", "yaw"), 0.0) >= COUPLED * body:
                out[m] = f"{b}, with body yaw"
        elif b.startswith(("bogie ", "wheelset ")):
            kind = "truck" if b.startswith("bogie ") else "wheelset"
            word = b.split()[1]
            motion = next((k for k, v in MOTION.items() if v == word), "y")
            out[m] = f"{b} {_signs(shape, kind, motion)}"
    total = Counter(out)
    seen = Counter()
    final = []
    for name in out:
        seen[name] += 1
        final.append(name if total[name] < 2 or seen[name] == 1 else
                     f"{name} ({_ordinal(seen[name])})")
    return final


def _ordinal(k: int) -> str:
    return {1: "1st", 2: "2nd", 3: "3rd"}.get(k, f"{k}th")
