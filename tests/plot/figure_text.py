"""Figures a reader can read (issue 29): what is wrong with a figure's text. Each figure is
drawn as the CLI draws it and its text artists measured against the figure's bounding box
and against each other (matplotlib's get_window_extent)."""

import itertools

import numpy as np


def text_problems(fig) -> list:
    """What is wrong with a figure's text: a label outside the figure, or two labels on top
    of each other (by more than 2 px each way)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    FigureCanvasAgg(fig)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    box = fig.bbox
    texts = [t for t in _drawn_texts(fig) if t.get_visible() and t.get_text().strip()
             and t.get_window_extent(r).width > 0]
    out = []
    boxes = []
    for t in texts:
        b = t.get_window_extent(r)
        if b.x0 < box.x0 - 1 or b.y0 < box.y0 - 1 or b.x1 > box.x1 + 1 or b.y1 > box.y1 + 1:
            out.append(f"outside the figure: {t.get_text()!r}")
        boxes.append((t, b.padded(-2)))
    for (t1, b1), (t2, b2) in itertools.combinations(boxes, 2):
        if b1.overlaps(b2):
            out.append(f"overlap: {t1.get_text()!r} / {t2.get_text()!r}")
    return (out + unreachable_legend_entries(fig) + hidden_lines(fig)
            + legend_lines_without_lines(fig) + long_titles(fig))


def _xy(line):
    return (np.asarray(line.get_xdata(), float).ravel(),
            np.asarray(line.get_ydata(), float).ravel())


def hidden_lines(fig) -> list:
    """A legend entry whose line a later one covers: the same points, drawn after it no
    thinner, so that nothing of it shows (issue 48: wheelsets under wheelset 4, a curve
    under its mirror image, one device's curve under another's)."""
    out = []
    for ax in fig.axes:
        lines = [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")
                 and ln.get_visible() and ln.get_transform() == ax.transData]
        for a, b in itertools.combinations(lines, 2):  # b drawn after a
            (xa, ya), (xb, yb) = _xy(a), _xy(b)
            if xa.shape != xb.shape or not xa.size:
                continue
            same = np.allclose(xa, xb, equal_nan=True) and np.allclose(ya, yb, equal_nan=True)
            if same and b.get_zorder() >= a.get_zorder() and \
                    b.get_linewidth() >= a.get_linewidth() and a.get_marker() in ("None", ""):
                out.append(f"line hidden: {a.get_label()!r} under {b.get_label()!r}")
    return out


def legend_lines_without_lines(fig) -> list:
    """A legend entry for a line that draws nothing: one point and no marker (an empty line
    is a legend key on purpose: a style drawn elsewhere)."""
    out = []
    for ax in fig.axes:
        for ln in ax.get_lines():
            if ln.get_label().startswith("_") or ln.get_transform() != ax.transData:
                continue
            x, y = _xy(ln)
            shown = np.isfinite(x) & np.isfinite(y)
            if shown.sum() == 1 and ln.get_marker() in ("None", "", None):
                out.append(f"legend entry without a line: {ln.get_label()!r}")
    return out


def long_titles(fig, most: int = 3) -> list:
    """A title of more than ``most`` lines (a suptitle wrapped to four lines)."""
    titles = list(fig.texts) + [t for ax in fig.axes for t in
                                (ax.title, ax._left_title, ax._right_title)]
    return [f"title of {t.get_text().count(chr(10)) + 1} lines: {t.get_text()[:60]!r}"
            for t in titles if t.get_text().count("\n") >= most]


def colour_of(fig, label_start: str) -> set:
    """The colours of the lines whose label starts with ``label_start``."""
    from matplotlib.colors import to_hex

    return {to_hex(ln.get_color()) for ax in fig.axes for ln in ax.get_lines()
            if ln.get_label().startswith(label_start)}


def other_colours(fig, label_start: str) -> set:
    """The colours of every other labelled line (wheels, wheelsets, limits)."""
    from matplotlib.colors import to_hex

    return {to_hex(ln.get_color()) for ax in fig.axes for ln in ax.get_lines()
            if not ln.get_label().startswith(("_", label_start))}


def unreachable_legend_entries(fig) -> list:
    """Legend entries of horizontal or vertical lines that lie outside their axes' view:
    a reader looks for the line and cannot find it (issue 36: the overturning roll listed on
    a roll axis that never reaches it)."""
    out = []
    for ax in fig.axes:
        lo_y, hi_y = sorted(ax.get_ylim())
        lo_x, hi_x = sorted(ax.get_xlim())
        for line in ax.get_lines():
            label = line.get_label()
            if label.startswith("_"):
                continue
            x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
            if line.get_transform() != ax.transData:  # axhline/axvline: blended transforms
                tx = line.get_transform()
                if tx.contains_branch_seperately(ax.transData)[1] and y.size and (
                        y[0] < lo_y or y[0] > hi_y):
                    out.append(f"legend entry off the axis: {label!r} at y = {y[0]:g}")
                elif tx.contains_branch_seperately(ax.transData)[0] and x.size and (
                        x[0] < lo_x or x[0] > hi_x):
                    out.append(f"legend entry off the axis: {label!r} at x = {x[0]:g}")
    return out


def _drawn_texts(fig):
    """The text artists a figure draws: its own texts, and per axes the titles, axis labels,
    annotations, legend and the tick labels of the ticks inside the view (matplotlib keeps
    labels of ticks outside it, which it does not draw)."""
    out = list(fig.texts)  # the suptitle among them
    for legend in fig.legends:
        out += legend.get_texts()
    for ax in fig.axes:
        out += [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label]
        out += ax.texts
        if ax.get_legend() is not None:
            out += ax.get_legend().get_texts()
        for axis in (ax.xaxis, ax.yaxis):
            if not axis.get_visible():
                continue
            for tick in axis._update_ticks():
                out += [lab for lab, on in ((tick.label1, tick.label1.get_visible()),
                                            (tick.label2, tick.label2.get_visible())) if on]
    return list({id(t): t for t in out}.values())


def _check(figs):
    assert figs
    problems = {i: text_problems(f) for i, f in enumerate(figs)}
    assert not any(problems.values()), problems
