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
    return out + unreachable_legend_entries(fig)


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
