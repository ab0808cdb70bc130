"""PNG figures of trajectory and summary tables, after Khan (2023) chapter IV, Figs 25-42.

Every function takes DataFrames with the columns of
:func:`hgvmodel.analysis.results.trajectory_frame` (or of the summary rows of
:func:`hgvmodel.analysis.results.summary_row`), writes its PNG atomically (temporary file in
the same folder, then :func:`os.replace`) and returns the path.

matplotlib is imported inside the functions so that importing this module (and starting the
CLI) stays fast. Figures are built on the Agg canvas directly, never through ``pyplot``, with
fixed margins, and written by :func:`~hgvmodel.analysis.canvas.save_figure`
(:mod:`hgvmodel.analysis.canvas`).

References
----------
.. [1] A. Khan, "Hypersonic Glide Vehicle Trajectory Optimization with Aerothermodynamic
   Constraints", MS thesis, AFIT, 2023, chapter IV.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from hgvmodel.analysis.canvas import DPI, TITLE_PLACE, figure_axes, grid_margins, save_figure

if TYPE_CHECKING:
    import pandas as pd

#: Margins of :func:`plot_verification`'s 2 x 3 grid [in]
#: (:func:`~hgvmodel.analysis.canvas.grid_margins`): room for the two-line title, each panel's
#: title, y tick labels of up to six characters and labels.
VERIFICATION_MARGINS_IN = {
    "left": 0.9,
    "right": 0.15,
    "bottom": 0.55,
    "top": 0.8,
    "wgap": 0.85,
    "hgap": 0.4,
}
#: Margins of :func:`plot_mesh_convergence`'s rows of two axes [in] (the top one without a
#: title): room for objective tick labels of up to eight characters ("−0.59005").
MESH_CONVERGENCE_MARGINS_IN = {
    "left": 1.15,
    "right": 0.15,
    "bottom": 0.55,
    "wgap": 0.95,
    "hgap": 0.85,
}
TIME_LABEL = "time [s]"
LIMIT_STYLE = {"linestyle": "--", "linewidth": 1.0}

# Column-name unit suffixes (as written by hgvmodel.analysis.results) -> axis-label units;
# longest first.
_UNITS = {
    "_kg_m_s2": "kg/(m s²)",
    "_kg_m3": "kg/m³",
    "_kW_m2": "kW/m²",
    "_MJ_m2": "MJ/m²",
    "_m_s2": "m/s²",
    "_km_s": "km/s",
    "_m_s": "m/s",
    "_deg": "deg",
    "_kPa": "kPa",
    "_km": "km",
    "_K": "K",
    "_m": "m",
    "_s": "s",
}


class V2RhoPeak(NamedTuple):
    r"""Where :math:`V^2\rho` peaks along a trajectory (thesis Fig. 30)."""

    row: int
    """Positional row index of the peak."""
    time_s: float
    v2rho_kg_m_s2: float
    speed_km_s: float
    altitude_km: float
    density_kg_m3: float


def v2rho_peak(frame: pd.DataFrame) -> V2RhoPeak:
    r"""Locate the maximum of the drag term :math:`V^2\rho` of thesis Eq. 26.

    Parameters
    ----------
    frame : pandas.DataFrame
        Trajectory table with ``time_s`` [s], ``v2rho_kg_m_s2`` [kg/(m s^2)], ``speed_km_s``
        [km/s], ``altitude_km`` [km] and ``density_kg_m3`` [kg/m^3]. NaN rows are ignored.

    Returns
    -------
    V2RhoPeak
        Row, time [s], peak value [kg/(m s^2)] and the speed [km/s], altitude [km] and density
        [kg/m^3] there.

    Raises
    ------
    ValueError
        If the ``v2rho_kg_m_s2`` column is empty or all NaN.

    References
    ----------
    Khan (2023), Eq. 26 and Fig. 30: the thesis reports the peak at 3.4 km/s, about 24 km.
    """
    values = _column(frame, "v2rho_kg_m_s2").to_numpy(dtype=float)
    if not np.any(np.isfinite(values)):
        raise ValueError("v2rho_kg_m_s2 has no finite value; cannot locate its peak")
    row = int(np.nanargmax(values))
    at = frame.iloc[row]
    return V2RhoPeak(
        row=row,
        time_s=float(at["time_s"]),
        v2rho_kg_m_s2=float(values[row]),
        speed_km_s=float(at["speed_km_s"]),
        altitude_km=float(at["altitude_km"]),
        density_kg_m3=float(at["density_kg_m3"]),
    )


def tradeoff_points(
    summary: pd.DataFrame, x: str, y: str, group: str = "heating_model"
) -> dict[str, pd.DataFrame]:
    """Split summary rows into one ``step``/``x``/``y`` table per group, sorted by step.

    Rows whose ``group`` is empty or NaN (an unconstrained step, e.g. thesis Step 3, whose heating
    is evaluated post hoc with every model) join every group. ``x`` and ``y`` may contain
    ``{group}``, replaced by the group's value, e.g. ``"peak_heat_rate_{group}_kW_m2"``. Rows with
    NaN ``x`` or ``y`` are dropped.

    Parameters
    ----------
    summary : pandas.DataFrame
        Summary table, one row per step, with a ``step`` column.
    x, y : str
        Column names (or ``{group}`` templates of them).
    group : str
        Column whose values name the lines.

    Returns
    -------
    dict of str to pandas.DataFrame
        Per group value, a table with columns ``step``, ``x`` and ``y``. If no row has a group,
        a single entry keyed ``""``.
    """
    labels = _column(summary, group).fillna("").astype(str)
    groups = list(dict.fromkeys(label for label in labels if label)) or [""]
    points = {}
    for name in groups:
        rows = summary[(labels == name) | (labels == "")]
        table = rows.assign(
            x=_column(rows, x.format(group=name)), y=_column(rows, y.format(group=name))
        )[["step", "x", "y"]]
        points[name] = table.dropna().sort_values("step").reset_index(drop=True)
    return points


def plot_continuation_steps(frames: Mapping[str, pd.DataFrame], out_dir) -> list[Path]:
    """Overlay the trajectories of several continuation steps, thesis Figs 25-28.

    Parameters
    ----------
    frames : mapping of str to pandas.DataFrame
        Trajectory tables keyed by the legend label (e.g. the step name).
    out_dir : path-like
        Folder for ``altitude.png`` (Fig. 25, altitude [km] vs time [s]), ``ground_track.png``
        (Fig. 26, latitude vs longitude [deg]; circles mark the start), ``bank.png`` (Fig. 27,
        bank angle [deg] vs time) and ``speed.png`` (Fig. 28, speed [km/s] vs time). Created if
        missing.

    Returns
    -------
    list of pathlib.Path
        The four files, in that order.
    """
    figures = (
        ("altitude.png", "time_s", "altitude_km", "Altitude trajectory (Khan 2023, Fig. 25)"),
        ("ground_track.png", "longitude_deg", "latitude_deg", "Ground track (Khan 2023, Fig. 26)"),
        ("bank.png", "time_s", "bank_deg", "Bank angle control (Khan 2023, Fig. 27)"),
        ("speed.png", "time_s", "speed_km_s", "Speed (Khan 2023, Fig. 28)"),
    )
    paths = []
    for name, x, y, title in figures:
        path = Path(out_dir) / name
        with figure_axes(path, title, axis_label(x), axis_label(y)) as ax:
            for key, frame in nonempty_frames(frames).items():
                (line,) = ax.plot(_column(frame, x, key), _column(frame, y, key), label=key)
                if x != "time_s":
                    ax.plot(frame[x].iloc[0], frame[y].iloc[0], "o", color=line.get_color())
        paths.append(path)
    return paths


def plot_speed_rate_terms(frame: pd.DataFrame, out_path, *, title: str | None = None) -> Path:
    r"""The drag and gravity terms of the speed rate, thesis Eq. 27d / Fig. 29, and their sum.

    Parameters
    ----------
    frame : pandas.DataFrame
        Trajectory table with ``time_s`` [s], ``drag_acceleration_m_s2`` (:math:`-D/m`) and
        ``gravity_acceleration_m_s2`` (:math:`-g\sin\gamma`) [m/s^2].
    out_path : path-like
        PNG file to write.
    title : str, optional
        Figure title; defaults to the thesis figure.

    Returns
    -------
    pathlib.Path
    """
    path = Path(out_path)
    drag = _column(frame, "drag_acceleration_m_s2")
    gravity = _column(frame, "gravity_acceleration_m_s2")
    time = _column(frame, "time_s")
    with figure_axes(
        path, title or "Terms of Eq. 27d (Khan 2023, Fig. 29)", TIME_LABEL, "acceleration [m/s²]"
    ) as ax:
        ax.plot(time, drag, label="drag term  −D/m")
        ax.plot(time, gravity, label="gravity term  −g sin γ")
        ax.plot(time, drag + gravity, "k--", linewidth=1.0, label="dV/dt (sum)")
    return path


def plot_v2rho(frame: pd.DataFrame, out_path, *, title: str | None = None) -> Path:
    r""":math:`V^2\rho` vs time with its peak (from :func:`v2rho_peak`) marked, thesis Fig. 30.

    Parameters
    ----------
    frame : pandas.DataFrame
        Trajectory table, see :func:`v2rho_peak`.
    out_path : path-like
        PNG file to write.
    title : str, optional
        Figure title; defaults to the thesis figure.

    Returns
    -------
    pathlib.Path
    """
    path = Path(out_path)
    peak = v2rho_peak(frame)
    time = _column(frame, "time_s")
    title = title or "V²ρ term of drag, Eq. 26 (Khan 2023, Fig. 30)"
    with figure_axes(
        path, title, TIME_LABEL, axis_label("v2rho_kg_m_s2").replace("v2rho", "V²ρ")
    ) as ax:
        ax.plot(time, frame["v2rho_kg_m_s2"], label="V²ρ")
        ax.plot(peak.time_s, peak.v2rho_kg_m_s2, "o", color="tab:red", label="peak")
        # Put the note on the side of the peak with more room.
        left = peak.time_s > 0.5 * (time.min() + time.max())
        ax.annotate(
            f"peak {peak.v2rho_kg_m_s2:.3g} kg/(m s²) at t = {peak.time_s:.0f} s\n"
            f"V = {peak.speed_km_s:.2f} km/s, h = {peak.altitude_km:.1f} km\n"
            f"ρ = {peak.density_kg_m3:.3g} kg/m³",
            xy=(peak.time_s, peak.v2rho_kg_m_s2),
            xytext=(-20 if left else 20, -40),
            textcoords="offset points",
            ha="right" if left else "left",
            va="top",
            fontsize=8,
            arrowprops={"arrowstyle": "->", "color": "0.3"},
            bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.8},
        )
    return path


def plot_heat_rates_all_models(
    frame: pd.DataFrame,
    out_path,
    limit_kW_m2: float | None = None,
    *,
    title: str | None = None,
) -> Path:
    """Every ``heat_rate_<model>_kW_m2`` column of one trajectory vs time, thesis Figs 34-36.

    Parameters
    ----------
    frame : pandas.DataFrame
        Trajectory table with ``time_s`` [s] and one or more heat-rate columns [kW/m^2].
    out_path : path-like
        PNG file to write.
    limit_kW_m2 : float, optional
        Heat-rate limit [kW/m^2], drawn as a dashed horizontal line.
    title : str, optional
        Figure title; defaults to naming Figs 34-36.

    Returns
    -------
    pathlib.Path
    """
    path = Path(out_path)
    columns = _model_columns(frame, "heat_rate_", "_kW_m2")
    title = title or "Heat rate of every heating model (Khan 2023, Figs 34-36)"
    with figure_axes(path, title, TIME_LABEL, "stagnation-point heat rate [kW/m²]") as ax:
        for model, column in columns.items():
            ax.plot(frame["time_s"], frame[column], label=_model_label(model))
        if limit_kW_m2 is not None:
            ax.axhline(
                limit_kW_m2, color="k", label=f"limit {limit_kW_m2:,.0f} kW/m²", **LIMIT_STYLE
            )
    return path


def plot_profiles_by_step(
    frames: Mapping[str, pd.DataFrame],
    column: str,
    out_path,
    ylabel: str | None = None,
    limits_kW_m2: Mapping[str, float | None] | None = None,
    *,
    title: str | None = None,
    limit_unit: str = "kW/m²",
    limit_format: str = ",.0f",
) -> Path:
    """One column vs time for several trajectories, thesis Figs 31-33 and 37-38.

    Parameters
    ----------
    frames : mapping of str to pandas.DataFrame
        Trajectory tables keyed by legend label (a step, or a heating model).
    column : str
        Column to plot, e.g. ``heat_rate_chapman_kW_m2``, ``altitude_km``, ``speed_km_s``.
    out_path : path-like
        PNG file to write.
    ylabel : str, optional
        y-axis label with units; defaults to one derived from ``column``.
    limits_kW_m2 : mapping of str to float, optional
        Heat-rate limit [kW/m^2] per key of ``frames``, drawn dashed in that entry's colour;
        ``None`` or NaN values (an unconstrained step) are skipped.
    title : str, optional
        Figure title; defaults to naming Figs 31-33 and 37-38.
    limit_unit, limit_format : str
        Unit and format of the limits in the legend (default kW/m², ``",.0f"``), for limits
        on another quantity (in the units of ``column``).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    KeyError
        If ``limits_kW_m2`` has a key that is not in ``frames``, or a frame lacks ``column``.
    """
    path = Path(out_path)
    limits = dict(limits_kW_m2 or {})
    unknown = set(limits) - set(frames)
    if unknown:
        raise KeyError(f"limits_kW_m2 keys {sorted(unknown)} are not in frames {list(frames)}")
    title = title or f"{axis_label(column, units=False)} by step (Khan 2023, Figs 31-33, 37-38)"
    with figure_axes(path, title, TIME_LABEL, ylabel or axis_label(column)) as ax:
        for key, frame in nonempty_frames(frames).items():
            (line,) = ax.plot(_column(frame, "time_s", key), _column(frame, column, key), label=key)
            limit = limits.get(key)
            if limit is not None and np.isfinite(limit):
                label = f"{key} limit {limit:{limit_format}} {limit_unit}"
                ax.axhline(limit, color=line.get_color(), label=label, **LIMIT_STYLE)
    return path


def plot_summary_tradeoff(
    summary: pd.DataFrame,
    x: str,
    y: str,
    out_path,
    group: str = "heating_model",
    xlabel: str | None = None,
    ylabel: str | None = None,
    *,
    title: str | None = None,
    invert_x: bool = False,
) -> Path:
    """Lines and markers of ``y`` vs ``x`` per group, each point labelled with its step.

    Thesis Fig. 39 (``x="euclidean_range_km"``, ``y="peak_heat_rate_{group}_kW_m2"``,
    ``invert_x=True``) and Fig. 42 (``x="peak_heat_rate_{group}_kW_m2"``,
    ``y="heat_load_{group}_MJ_m2"``). Filter ``summary`` to the steps wanted (thesis: 3-7).

    Parameters
    ----------
    summary : pandas.DataFrame
        Summary table with a ``step`` column; grouped by :func:`tradeoff_points`.
    x, y : str
        Column names, optionally containing ``{group}``.
    out_path : path-like
        PNG file to write.
    group : str
        Column naming the lines (default ``heating_model``).
    xlabel, ylabel : str, optional
        Axis labels with units; default derived from the column names.
    title : str, optional
        Figure title; defaults to naming Figs 39 and 42.
    invert_x : bool
        Larger ``x`` on the left, as in thesis Fig. 39.

    Returns
    -------
    pathlib.Path
    """
    path = Path(out_path)
    points = tradeoff_points(summary, x, y, group)
    title = (
        title
        or f"{axis_label(y, units=False)} vs {axis_label(x, units=False)} (Khan 2023, Figs 39, 42)"
    )
    with figure_axes(path, title, xlabel or axis_label(x), ylabel or axis_label(y)) as ax:
        for name, table in points.items():
            ax.plot(table["x"], table["y"], "o-", label=_model_label(name) if name else None)
            for step, px, py in table.itertuples(index=False):
                ax.annotate(
                    str(step), (px, py), xytext=(4, 4), textcoords="offset points", fontsize=8
                )
        if invert_x:
            ax.invert_xaxis()
    return path


def plot_heat_load_histories(
    frames: Mapping[str, pd.DataFrame],
    out_path,
    column_for: Callable[[str], str] | None = None,
    *,
    title: str | None = None,
) -> Path:
    """Integrated heat load [MJ/m^2] vs time, thesis Figs 40-41.

    Parameters
    ----------
    frames : mapping of str to pandas.DataFrame
        Trajectory tables keyed by legend label.
    out_path : path-like
        PNG file to write.
    column_for : callable, optional
        ``column_for(key)`` names the heat-load column plotted for that entry (labelled
        ``key``), e.g. ``lambda model: f"heat_load_{model}_MJ_m2"`` for frames keyed by the
        model that constrained them (Figs 40-41). By default every ``heat_load_<model>_MJ_m2``
        column of each frame is drawn, labelled ``key, model``.
    title : str, optional
        Figure title; defaults to naming Figs 40-41.

    Returns
    -------
    pathlib.Path
    """
    path = Path(out_path)
    title = title or "Integrated heat load (Khan 2023, Figs 40-41)"
    with figure_axes(path, title, TIME_LABEL, "heat load [MJ/m²]") as ax:
        for key, frame in nonempty_frames(frames).items():
            if column_for is not None:
                columns = {key: column_for(key)}
            else:
                columns = {
                    f"{key}, {_model_label(model)}": column
                    for model, column in _model_columns(frame, "heat_load_", "_MJ_m2").items()
                }
            for label, column in columns.items():
                ax.plot(_column(frame, "time_s", key), _column(frame, column, key), label=label)
    return path


#: Panels of :func:`plot_verification`: state, axis label, SI -> display factor.
_VERIFICATION_PANELS = (
    ("altitude", "altitude [km]", 1e-3),
    ("speed", "speed [km/s]", 1e-3),
    ("flight_path_angle", "flight-path angle [deg]", 180.0 / np.pi),
    ("heading", "heading [deg]", 180.0 / np.pi),
    ("latitude", "latitude [deg]", 180.0 / np.pi),
    ("longitude", "longitude [deg]", 180.0 / np.pi),
)


def plot_verification(trajectory, propagated, out_path, *, title: str | None = None) -> Path:
    """Collocation states (markers) over their re-propagation (lines), one panel per state.

    A 2x3 grid: altitude [km], speed [km/s], flight-path angle, heading, latitude and
    longitude [deg] against time [s]. The title gives the largest normalized difference,
    normalized as :mod:`hgvmodel.analysis.verification` does (per state by ``max |x| + unit``).

    Parameters
    ----------
    trajectory : hgvmodel.trajectory.Trajectory
        The collocation solution (SI units).
    propagated : hgvmodel.trajectory.Trajectory
        Its re-propagation at the same nodes (``Verification.propagated``, SI units).
    out_path : path-like
        PNG file to write (atomically).
    title : str, optional
        First title line; the error is always appended.

    Returns
    -------
    pathlib.Path
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from hgvmodel.physics.dynamics import STATE_UNITS

    if np.shape(propagated.time) != np.shape(trajectory.time):
        raise ValueError(
            f"propagated has {np.size(propagated.time)} nodes, trajectory has "
            f"{np.size(trajectory.time)}; pass Verification.propagated of this trajectory"
        )
    errors = []
    for name, _, _ in _VERIFICATION_PANELS:
        collocation = np.asarray(trajectory.states[name], dtype=float)
        scale = np.max(np.abs(collocation)) + STATE_UNITS[name]
        errors.append(np.max(np.abs(np.asarray(propagated.states[name]) - collocation)) / scale)
    path = Path(out_path)
    figure = Figure(figsize=(11.0, 6.5), dpi=DPI)
    FigureCanvasAgg(figure)
    grid_margins(figure, 2, 3, **VERIFICATION_MARGINS_IN)
    axes = figure.subplots(2, 3, sharex=True)
    markers = {"marker": "o", "markersize": 3, "linestyle": "none", "fillstyle": "none"}
    panels = zip(axes.flat, _VERIFICATION_PANELS, errors, strict=True)
    for ax, (name, label, factor), error in panels:
        ax.plot(
            propagated.time,
            np.asarray(propagated.states[name]) * factor,
            "-",
            color="tab:blue",
            linewidth=1.2,
            label="re-propagated (DOP853)",
        )
        ax.plot(
            trajectory.time,
            np.asarray(trajectory.states[name]) * factor,
            color="tab:red",
            label="collocation nodes",
            **markers,
        )
        ax.set_ylabel(label)
        ax.set_title(f"max normalized error {error:.2e}", fontsize=9, **TITLE_PLACE)
        ax.grid(True, alpha=0.35)
    for ax in axes[-1]:
        ax.set_xlabel(TIME_LABEL)
    axes.flat[0].legend(fontsize=8)
    heading = title or "Collocation solution vs re-propagated control"
    figure.suptitle(f"{heading}\nmax normalized state error {max(errors):.3e}", fontsize=11)
    return save_figure(figure, path)


def plot_mesh_convergence(table: pd.DataFrame, out_path, *, title: str | None = None) -> Path:
    """Objective and verification errors against the number of elements, one row per case.

    Left: the objective against elements (log x). Right, log-log: ``max_state_error`` and
    ``max_element_error`` (normalized) against elements.

    Parameters
    ----------
    table : pandas.DataFrame
        Columns ``elements``, ``objective``, ``max_state_error``, ``max_element_error`` and
        optionally ``case`` (one row of panels per case), e.g. from
        ``studies/mesh_convergence.py``. Rows with NaN values (failed solves) are skipped.
    out_path : path-like
        PNG file to write (atomically).
    title : str, optional
        Figure title.

    Returns
    -------
    pathlib.Path
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    for column in ("elements", "objective", "max_state_error", "max_element_error"):
        _column(table, column)
    cases = list(dict.fromkeys(table["case"])) if "case" in table else [""]
    if not cases:
        raise ValueError("no mesh-convergence rows to plot")
    path = Path(out_path)
    figure = Figure(figsize=(10.0, 3.6 * len(cases)), dpi=DPI)
    FigureCanvasAgg(figure)
    margins = {**MESH_CONVERGENCE_MARGINS_IN, "top": 0.7 if title else 0.35}
    grid_margins(figure, len(cases), 2, **margins)
    axes = np.atleast_2d(figure.subplots(len(cases), 2, squeeze=False))
    for (objective_ax, error_ax), case in zip(axes, cases, strict=True):
        rows = table[table["case"] == case] if case else table
        rows = rows.sort_values("elements")
        solved = rows.dropna(subset=["objective"])
        objective_ax.plot(solved["elements"], solved["objective"], "o-")
        objective_ax.ticklabel_format(axis="y", useOffset=False)
        objective_ax.set(xlabel="elements", ylabel="objective (IPOPT, scaled)")
        objective_ax.set_title(
            f"{case}: objective" if case else "objective", fontsize=10, **TITLE_PLACE
        )
        for column, label in (
            ("max_state_error", "max state error (re-propagation)"),
            ("max_element_error", "max element error (local)"),
        ):
            points = rows[(rows[column] > 0) & np.isfinite(rows[column])]
            error_ax.loglog(points["elements"], points[column], "o-", label=label)
        error_ax.set(xlabel="elements", ylabel="normalized error")
        error_ax.set_title(
            f"{case}: verification error" if case else "verification error",
            fontsize=10,
            **TITLE_PLACE,
        )
        if error_ax.get_legend_handles_labels()[0]:
            error_ax.legend(fontsize=8)
        for ax in (objective_ax, error_ax):
            ax.set_xscale("log")
            ax.set_xticks(rows["elements"].to_numpy(), [str(n) for n in rows["elements"]])
            ax.minorticks_off()
            ax.grid(True, alpha=0.35)
    if title:
        figure.suptitle(title, fontsize=11)
    return save_figure(figure, path)


# --- shared helpers -------------------------------------------------------------------------


def _column(frame: pd.DataFrame, column: str, key: str | None = None) -> pd.Series:
    """``frame[column]``, or a KeyError naming the entry and the columns there are."""
    if column not in frame:
        where = f" of {key!r}" if key is not None else ""
        raise KeyError(f"no column {column!r} in the table{where}; columns: {list(frame.columns)}")
    return frame[column]


def _model_columns(frame: pd.DataFrame, prefix: str, suffix: str) -> dict[str, str]:
    """Heating-model name -> column, for columns named ``prefix + model + suffix``."""
    columns = {
        column[len(prefix) : -len(suffix)]: column
        for column in frame.columns
        if column.startswith(prefix) and column.endswith(suffix)
    }
    if not columns:
        raise KeyError(f"no {prefix}<model>{suffix} column; columns: {list(frame.columns)}")
    return columns


def nonempty_frames(frames: Mapping[str, pd.DataFrame]) -> Mapping[str, pd.DataFrame]:
    """``frames`` unchanged, or a ValueError if it holds no trajectory to plot.

    The multi-trajectory plots call it before they open a figure, so that an empty mapping
    is an error rather than a PNG with empty axes.
    """
    if not frames:
        raise ValueError("no trajectories to plot")
    return frames


def _model_label(name: str) -> str:
    """``sutton_graves`` -> ``Sutton Graves``."""
    return name.replace("_", " ").title()


def axis_label(column: str, *, units: bool = True) -> str:
    """Axis label from a column name: ``euclidean_range_km`` -> ``euclidean range [km]``."""
    column = column.replace("_{group}", "")
    for suffix, unit in _UNITS.items():
        if column.endswith(suffix):
            name = column[: -len(suffix)].replace("_", " ")
            return f"{name} [{unit}]" if units else name
    return column.replace("_", " ")
