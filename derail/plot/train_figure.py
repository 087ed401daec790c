"""The figure of a train's run: each car's body and wheels against time, the car that derailed
first at the top."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from derail.plot.canvas import _plt, _save
from derail.plot.run_figure import DERAIL_MARK, _excitation_text


def car_order(res) -> list:
    """The cars' indices as the figure stacks them: the car that derailed first, then the
    others front first."""
    first = res.derail_car - 1 if res.derailed else 0
    return [first] + [c for c in range(len(res.cars)) if c != first]


def train_figure(res, path) -> Path:
    """A train's run (``derail.run.trainset.TrainResult``) at a glance: a row per car (the
    car that derailed first on top), its body's lateral motion and roll on the left, its
    wheels' largest y_wr and lift on the right against the flange lines; the derailment
    instant marked in every panel."""
    plt = _plt()
    order = car_order(res)
    fig, axes = plt.subplots(len(order), 2, figsize=(12, 1.9 * len(order) + 1.3),
                             sharex=True, squeeze=False)
    for row, c in enumerate(order):
        car = res.cars[c]
        t = car.time
        left, right = axes[row]
        left.plot(t, car.column("body_y") * 1e3, color="k", lw=0.9, label="body lateral [mm]")
        left.plot(t, car.column("body_roll") * 1e3, color="C2", lw=0.9,
                  label="body roll [mrad]")
        left.set_ylabel(f"car {c + 1}")
        par = car.parameters
        right.plot(t, np.nanmax(np.abs(car.wheel["y_wr"]), axis=1) * 1e3, color="C0", lw=0.9,
                   label="largest |y_wr| of its wheels [mm]")
        right.plot(t, np.nanmax(car.wheel["lift"], axis=1) * 1e3, color="C3", lw=0.9,
                   label="largest wheel lift [mm]")
        right.axhline(par["y_jump_m"] * 1e3, color="0.4", ls=":", lw=0.8, label="flange y_J")
        for ax in (left, right):
            if res.derailed:
                ax.axvline(res.derail_time, **DERAIL_MARK,
                           label="derailment" if c == order[0] else None)
            ax.grid(alpha=0.3)
        if row == 0:
            left.legend(loc="upper left", fontsize=7)
            right.legend(loc="upper left", fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    sc = res.cars[0].scenario
    fig.suptitle(f"{len(order)} cars, {_excitation_text(sc)} at "
                 f"{float(sc.get('speed_kmh', 0)):g} km/h\n{res.message.split(';')[0]}",
                 fontsize=9)
    return _save(fig, path)
