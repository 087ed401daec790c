"""What every figure module shares: figures without pyplot (Agg, files only: no
screen needed) and their atomic write."""

from __future__ import annotations

from pathlib import Path


class _Figures:
    """Figures without pyplot: a ``matplotlib.figure.Figure`` drawn by Agg when saved (no
    global figure manager to import, no window, nothing to close)."""

    @staticmethod
    def subplots(*args, figsize=None, **kw):
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize)
        return fig, fig.subplots(*args, **kw)


def _plt():
    return _Figures


def _save(fig, path, dpi=110) -> Path:
    """Lay out and write a figure."""
    from derail.io import atomic_write

    fig.tight_layout()
    path = Path(path)
    with atomic_write(path, binary=True) as f:  # a rewrite keeps the old figure on failure
        fig.savefig(f, dpi=dpi, format=path.suffix.lstrip(".") or "png")
    return path
