"""What a wheel meets after its flange has passed the rail (docs/post-derailment.md): the
track bed, the rail head's side faces, and the axle boxes' L-shaped guides. Read from the
scenario's ``[track.bed]`` and ``[guides]`` tables; used only by a run that goes on after its
derailment (``solver.after_derailment`` > 0), except the guides, which touch a rail only once a
wheel has dropped beside it.

Each default is an estimate for a Shinkansen slab track and says where it comes from; none was
chosen by looking at a result.
"""

from __future__ import annotations

import dataclasses

from derail.errors import InputError, finite_number


def _check(owner: str, obj, positive=(), non_negative=()) -> None:
    for name in positive + non_negative:
        v = getattr(obj, name)
        if not finite_number(v) or (v <= 0.0 if name in positive else v < 0.0):
            raise InputError(f"{owner}.{name} must be a number {'>' if name in positive else '>='}"
                             f" 0, got {v!r}")
    mu = getattr(obj, "friction", None)
    if mu is not None and mu > 1.0:  # said as track.friction's is
        from derail.errors import implausible

        implausible(f"{owner}.friction", mu, "0.2 to 0.6 for steel on steel or on concrete")


@dataclasses.dataclass(frozen=True)
class Bed:
    """The surface a derailed wheel's flange tip lands and slides on."""

    #: m below the rail top. JIS 60 kg rail 174 mm high (JIS E 1101) on a direct fastening
    #: of about 26 mm (tie plate and pad) on the slab: 0.20 m (estimate)
    depth: float = 0.20
    #: N/m. A steel flange tip on concrete: the slab's local contact stiffness, of the order of
    #: a 30 GPa half-space under a 20 mm wide edge, E a = 6e8 N/m, halved for a worn or cracked
    #: surface: 3e8 N/m (estimate)
    stiffness: float = 3.0e8
    #: N s/m: the wheel's vertical mode on the bed (half a wheelset, 900 kg, on 3e8 N/m)
    #: critically damped at 20 %: 2 x 0.2 x sqrt(3e8 x 900) = 2.1e5 N s/m (estimate)
    damping: float = 2.1e5
    #: steel sliding on concrete, dry: 0.4-0.6 in handbook tables; 0.5
    friction: float = 0.5

    def __post_init__(self):
        _check("track.bed", self, positive=("depth", "stiffness"),
               non_negative=("damping", "friction"))


@dataclasses.dataclass(frozen=True)
class Faces:
    """A wheel pressed against a rail head's side face (after a derailment)."""

    #: N/m: the head's side loaded by a wheel's rim or flange, taken as the tread's vertical
    #: contact stiffness order (Hertz, 1e9 N/m) halved for the rail's lateral bending and
    #: fastening: 5e8 N/m (estimate)
    stiffness: float = 5.0e8
    #: N s/m: 20 % of critical on half a wheelset (900 kg): 2.7e5 N s/m (estimate)
    damping: float = 2.7e5

    def __post_init__(self):
        _check("track.faces", self, positive=("stiffness",), non_negative=("damping",))


#: m: the guides' smallest gap (the wheelset's offset when a wheel drops off the other
#: rail's field edge: the head's half width and the flange's reach, Guides.gap says why)
GUIDE_GAP_MIN = 0.09


@dataclasses.dataclass(frozen=True)
class Guides:
    """L-shaped guides under the axle boxes, outside each wheel (JR East's "vehicle guide",
    fitted to every Shinkansen car from 2008): once a wheel has dropped beside its rail, the
    guide of the other wheel hangs below the rail top on the field side of its own rail and
    stops the wheelset's sideways motion. Off by default. No dimension of the design is
    published that we hold: the defaults are estimates from the bogie's layout, each said
    below."""

    enabled: bool = False
    #: m, lateral gap of the guide's inner face to its rail head's field face, wheelset
    #: centred. The guide hangs under the axle box, about 1.0 m from the centre (a 2.0 m
    #: journal spacing), the head's field face is 0.75 m from it: 0.25 m less the bracket's
    #: half width, 0.20 m (estimate). It must exceed the 0.09 m the wheelset has moved when a
    #: wheel drops off the other rail's field edge (``edge_out``), or the guide would land on
    #: its own rail's head instead of beside it
    gap: float = 0.20
    #: m, height of the guide's lowest point above the rail top at rest: clear of the rail in
    #: running, below its top once a wheel has dropped the bed's depth less the flange height
    #: (0.17 m): 0.05 m (estimate)
    clearance: float = 0.05
    #: N/m, a steel bracket on the rail head: 2e8 N/m (estimate)
    stiffness: float = 2.0e8
    #: N s/m: 20 % of critical on half a wheelset on 2e8 N/m
    damping: float = 1.7e5
    #: steel on steel, sliding: 0.25, the scenario's wheel/rail friction of the paper
    friction: float = 0.25
    #: m, lateral distance of a guide from the wheelset centre (at the axle box)
    arm: float = 0.95

    def __post_init__(self):
        if not isinstance(self.enabled, bool):
            raise InputError(f"guides.enabled must be true or false, got {self.enabled!r}")
        _check("guides", self, positive=("gap", "stiffness", "arm"),
               non_negative=("clearance", "damping", "friction"))
        if self.gap <= GUIDE_GAP_MIN:  # such guides never meet their rail: a silent no-op
            raise InputError(f"guides.gap must exceed {GUIDE_GAP_MIN:g} m (the wheelset has "
                             f"moved that far when a wheel drops off the other rail's field "
                             f"edge; a guide nearer its rail lands on the rail's head and never "
                             f"beside it), got {self.gap:g} m")


#: m/s: Coulomb friction is mu N tanh(v / SLIP_V), full (99.5 %) past 0.3 m/s of sliding.
#: Its slope mu N / SLIP_V is a damper on what slides: on the 100 kg rail mass under a wheel
#: or guide on its head, or on a wheelset on the bed under an impact of 1 MN, 0.02 m/s gave
#: modes past RK-Gill's reach at the sub-steps the stability rule allows (runs diverged);
#: 0.1 m/s keeps the wheelset's within two sub-steps and leaves the rail's to the rule
SLIP_V = 0.1


def keys(cls) -> set:
    """The keys a scenario table of ``cls`` may have (its fields)."""
    return {f.name for f in dataclasses.fields(cls)}
