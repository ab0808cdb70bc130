"""Figures on matplotlib's Agg canvas, built for speed: fixed margins and titles (no layout
engine, nothing measured twice) and PNGs written by one draw and PIL (:func:`save_figure`).

matplotlib is imported inside the functions (importing this module stays fast); figures are
never made through ``pyplot``, so no global backend is switched and no figure outlives its
call (each is garbage once written).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from matplotlib.axes import Axes

FIGSIZE_IN = (7.0, 4.5)
DPI = 120
#: Margins of :func:`figure_axes`' axes (fractions of the figure), room for a title, tick
#: labels of up to six characters and axis labels.
AXES_MARGINS = {"left": 0.115, "right": 0.975, "bottom": 0.115, "top": 0.925}
#: ``set_title`` keywords of the titles of these figures: at the top of its axes. Without ``y``,
#: matplotlib places each title on every draw, measuring the x axes of the row for tick labels
#: on top (which these figures do not have; the place is the same).
TITLE_PLACE = {"y": 1.0}


@contextmanager
def figure_axes(path: Path, title: str, xlabel: str, ylabel: str) -> Iterator[Axes]:
    """Yield fresh axes; on clean exit add labels, grid and legend and save ``path`` atomically."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    # fixed margins for the one-axes figures: matplotlib's constrained layout measures every
    # text on every draw. No Figure.clear() after saving: it rebuilds every axes' ticks only
    # to drop them
    figure = Figure(figsize=FIGSIZE_IN, dpi=DPI)
    figure.subplots_adjust(**AXES_MARGINS)
    FigureCanvasAgg(figure)
    ax = figure.add_subplot()
    yield ax
    ax.set_title(title, fontsize=11, **TITLE_PLACE)
    ax.set(xlabel=xlabel, ylabel=ylabel)
    ax.grid(True, alpha=0.35)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    save_figure(figure, path)


def grid_margins(figure, rows: int, columns: int, *, left, right, bottom, top, wgap, hgap) -> None:
    """Fixed margins of a ``rows`` x ``columns`` grid of axes, in inches: from the figure's
    edges (``left``, ``right``, ``bottom``, ``top``) and between the axes (``wgap``,
    ``hgap``), for ``figure.subplots`` called after. Instead of matplotlib's constrained
    layout, which measures every text of the figure on each draw, and ``savefig`` draws a
    figure with it twice."""
    width, height = figure.get_size_inches()
    axes_width = (width - left - right - (columns - 1) * wgap) / columns
    axes_height = (height - bottom - top - (rows - 1) * hgap) / rows
    if axes_width <= 0 or axes_height <= 0:
        raise ValueError(f"margins leave no room for the axes of a {width} x {height} in figure")
    figure.subplots_adjust(
        left=left / width,
        right=1.0 - right / width,
        bottom=bottom / height,
        top=1.0 - top / height,
        wspace=wgap / axes_width,
        hspace=hgap / axes_height,
    )


def save_figure(figure, path: Path) -> Path:
    """Write ``figure`` (built on the Agg canvas) as PNG atomically (temporary file next to
    ``path``, then rename).

    One draw, then PIL: an opaque figure is written as RGB (alpha dropped) at zlib level 1,
    which encodes faster than matplotlib's ``savefig`` default (RGBA, level 6) and gives
    slightly smaller files; ``savefig`` also draws a figure with a layout engine twice (once
    to lay it out).
    """
    import io

    from PIL import Image, PngImagePlugin

    from hgvmodel.storage import atomic_write_bytes

    canvas = figure.canvas
    canvas.draw()  # runs the figure's layout engine, if any, then renders
    size = canvas.get_width_height()
    image = Image.frombuffer("RGBA", size, canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
    if figure.get_facecolor()[3] == 1.0:  # opaque: the alpha channel is 255 everywhere
        image = image.convert("RGB")
    info = PngImagePlugin.PngInfo()
    info.add_text("Software", f"Matplotlib version{_matplotlib_version()}, https://matplotlib.org/")
    buffer = io.BytesIO()
    image.save(buffer, format="png", compress_level=1, dpi=(figure.dpi,) * 2, pnginfo=info)
    return atomic_write_bytes(Path(path), buffer.getvalue())


def _matplotlib_version() -> str:
    import matplotlib

    return matplotlib.__version__
