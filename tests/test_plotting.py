"""Plotting: every figure function writes a readable PNG from small synthetic tables."""

from __future__ import annotations

import math
import struct
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from hgvmodel.analysis import plotting

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
MODELS = ("chapman", "sutton_graves")


def trajectory(scale: float = 1.0, rows: int = 25) -> pd.DataFrame:
    """A glide-like table with the columns of ``results.trajectory_frame`` (no solver)."""
    time = np.linspace(0.0, 700.0 * scale, rows)
    fraction = time / time[-1]
    altitude_km = 66.0 - 46.0 * fraction
    speed_km_s = 6.0 - 4.0 * fraction**2
    density = 1.225 * np.exp(-altitude_km / 7.2)
    v2rho = (speed_km_s * 1e3) ** 2 * density
    frame = pd.DataFrame(
        {
            "time_s": time,
            "altitude_km": altitude_km,
            "longitude_deg": 30.0 * fraction,
            "latitude_deg": 2.0 * fraction**2,
            "speed_km_s": speed_km_s,
            "flight_path_angle_deg": -2.0 * fraction,
            "heading_deg": 90.0 - 5.0 * fraction,
            "bank_deg": np.where(fraction < 0.5, 60.0, -60.0),
            "density_kg_m3": density,
            "dynamic_pressure_kPa": 0.5 * v2rho / 1e3,
            "v2rho_kg_m_s2": v2rho,
            "drag_acceleration_m_s2": -1e-3 * v2rho,
            "gravity_acceleration_m_s2": -9.5 * np.sin(np.radians(-2.0 * fraction)),
        }
    )
    for factor, model in zip((1.0, 1.07), MODELS, strict=True):
        rate = factor * 1.7e4 * np.sin(np.pi * fraction) ** 2
        frame[f"heat_rate_{model}_kW_m2"] = rate
        frame[f"heat_load_{model}_MJ_m2"] = (
            np.concatenate(([0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(time)))) / 1e3
        )
        frame[f"wall_temperature_{model}_K"] = 4000.0 * np.sin(np.pi * fraction)
    return frame


def steps() -> dict[str, pd.DataFrame]:
    return {f"step{n}": trajectory(scale) for n, scale in ((4, 1.0), (5, 0.9), (6, 0.8))}


def summary() -> pd.DataFrame:
    """Step 3 is unconstrained (empty heating_model): its heating is post hoc for every model."""
    rows = [{"step": 3, "heating_model": "", "euclidean_range_km": 3397.0}]
    for model, offset in zip(MODELS, (0.0, 500.0), strict=True):
        for step, limit in ((4, 1.8e4), (5, 1.7e4)):
            rows.append(
                {"step": step, "heating_model": model, "euclidean_range_km": limit / 5.3 - offset}
            )
    table = pd.DataFrame(rows)
    for model in MODELS:
        table[f"peak_heat_rate_{model}_kW_m2"] = 1.6e4 + 100.0 * table["step"]
        table[f"heat_load_{model}_MJ_m2"] = 5e3 + 10.0 * table["step"]
    return table


def assert_png(path, width: int = 840, height: int = 540) -> None:
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert len(data) > 10_000, f"{path.name} is only {len(data)} bytes"
    # The IHDR chunk follows the signature: length, b"IHDR", width, height (big-endian).
    assert data[12:16] == b"IHDR"
    assert struct.unpack(">II", data[16:24]) == (width, height)  # 7 x 4.5 in at 120 dpi
    assert not list(path.parent.glob(".*.tmp")), "temporary file left behind"


def test_continuation_steps_writes_four_figures(tmp_path):
    paths = plotting.plot_continuation_steps(steps(), tmp_path / "new")
    assert [p.name for p in paths] == ["altitude.png", "ground_track.png", "bank.png", "speed.png"]
    for path in paths:
        assert_png(path)


def test_speed_rate_terms(tmp_path):
    assert_png(plotting.plot_speed_rate_terms(trajectory(), tmp_path / "fig29.png"))


def test_v2rho_peak_is_the_maximum_and_reports_state_there():
    frame = trajectory(rows=41)
    frame.loc[7, "v2rho_kg_m_s2"] = np.nan  # NaNs are skipped, not propagated
    values = frame["v2rho_kg_m_s2"].to_numpy()
    row = int(np.nanargmax(values))
    assert 0 < row < len(frame) - 1  # an interior peak, as in the thesis

    peak = plotting.v2rho_peak(frame)

    assert peak.row == row
    assert peak.v2rho_kg_m_s2 == pytest.approx(np.nanmax(values))
    assert peak.time_s == pytest.approx(frame["time_s"][row])
    assert peak.speed_km_s == pytest.approx(frame["speed_km_s"][row])
    assert peak.altitude_km == pytest.approx(frame["altitude_km"][row])
    assert peak.density_kg_m3 == pytest.approx(frame["density_kg_m3"][row])
    assert peak.v2rho_kg_m_s2 == pytest.approx((peak.speed_km_s * 1e3) ** 2 * peak.density_kg_m3)


def test_v2rho_peak_hand_made_table_and_non_default_index():
    frame = pd.DataFrame(
        {
            "time_s": [0.0, 100.0, 200.0, 300.0],
            "v2rho_kg_m_s2": [1.0, 5.0, 3.0, 2.0],
            "speed_km_s": [6.0, 5.0, 4.0, 3.0],
            "altitude_km": [60.0, 40.0, 30.0, 25.0],
            "density_kg_m3": [0.1, 0.2, 0.3, 0.4],
        },
        index=[10, 11, 12, 13],
    )
    assert plotting.v2rho_peak(frame) == (1, 100.0, 5.0, 5.0, 40.0, 0.2)


def test_v2rho_peak_without_finite_values_raises():
    frame = trajectory(rows=3).assign(v2rho_kg_m_s2=math.nan)
    with pytest.raises(ValueError, match="no finite value"):
        plotting.v2rho_peak(frame)


def test_v2rho(tmp_path):
    assert_png(plotting.plot_v2rho(trajectory(), tmp_path / "fig30.png"))


@pytest.mark.parametrize("limit", [None, 1.8e4])
def test_heat_rates_all_models(tmp_path, limit):
    path = plotting.plot_heat_rates_all_models(trajectory(), tmp_path / "fig35.png", limit)
    assert_png(path)


@pytest.mark.parametrize("column", ["heat_rate_chapman_kW_m2", "altitude_km", "speed_km_s"])
def test_profiles_by_step(tmp_path, column):
    limits = {"step4": 1.8e4, "step5": 1.7e4, "step6": None} if "heat" in column else None
    path = plotting.plot_profiles_by_step(steps(), column, tmp_path / "p.png", "y [u]", limits)
    assert_png(path)


def test_profiles_by_step_rejects_limits_for_unknown_steps(tmp_path):
    with pytest.raises(KeyError, match="step9"):
        plotting.plot_profiles_by_step(
            steps(), "altitude_km", tmp_path / "p.png", "h", {"step9": 1}
        )


def test_missing_column_raises_and_writes_nothing(tmp_path):
    frames = {"bad": trajectory().drop(columns="speed_km_s")}
    with pytest.raises(KeyError, match="speed_km_s.*'bad'"):
        plotting.plot_profiles_by_step(frames, "speed_km_s", tmp_path / "p.png", "V [km/s]")
    assert list(tmp_path.iterdir()) == []


def test_tradeoff_points_puts_the_unconstrained_step_in_every_group():
    points = plotting.tradeoff_points(
        summary(), "euclidean_range_km", "peak_heat_rate_{group}_kW_m2"
    )
    assert list(points) == list(MODELS)
    for model in MODELS:
        table = points[model]
        assert table["step"].tolist() == [3, 4, 5]
        assert table["y"].tolist() == pytest.approx([1.63e4, 1.64e4, 1.65e4])
        assert table["x"].iloc[0] == 3397.0
    assert points["sutton_graves"]["x"].iloc[1] == pytest.approx(1.8e4 / 5.3 - 500.0)


def test_tradeoff_points_drops_rows_without_values():
    table = summary().assign(peak_heat_rate_kW_m2=lambda t: t["step"].where(t["step"] > 3))
    points = plotting.tradeoff_points(table, "euclidean_range_km", "peak_heat_rate_kW_m2")
    assert points["chapman"]["step"].tolist() == [4, 5]


@pytest.mark.parametrize(
    ("x", "y", "invert_x"),
    [
        ("euclidean_range_km", "peak_heat_rate_{group}_kW_m2", True),  # Fig. 39
        ("peak_heat_rate_{group}_kW_m2", "heat_load_{group}_MJ_m2", False),  # Fig. 42
    ],
)
def test_summary_tradeoff(tmp_path, x, y, invert_x):
    path = plotting.plot_summary_tradeoff(summary(), x, y, tmp_path / "t.png", invert_x=invert_x)
    assert_png(path)


@pytest.mark.parametrize("by_model", [False, True])
def test_heat_load_histories(tmp_path, by_model):
    frames = {model: trajectory(scale) for model, scale in zip(MODELS, (1.0, 0.9), strict=True)}
    column_for = (lambda model: f"heat_load_{model}_MJ_m2") if by_model else None
    assert_png(plotting.plot_heat_load_histories(frames, tmp_path / "fig40.png", column_for))


def test_existing_file_is_replaced(tmp_path):
    path = tmp_path / "fig29.png"
    path.write_bytes(b"stale")
    assert_png(plotting.plot_speed_rate_terms(trajectory(), path))


def test_label_from_column_name():
    assert plotting.axis_label("euclidean_range_km") == "euclidean range [km]"
    assert plotting.axis_label("speed_km_s") == "speed [km/s]"
    assert plotting.axis_label("peak_heat_rate_{group}_kW_m2") == "peak heat rate [kW/m²]"


def test_import_does_not_load_matplotlib():
    code = "import sys, hgvmodel.analysis.plotting; sys.exit('matplotlib' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


# --- multi-panel figures: fixed margins, nothing clipped ------------------------------------


def assert_laid_out(figure) -> None:
    """No layout engine (fixed margins), and every axes -- tick labels, axis labels, title,
    legend -- and the figure's title lie inside the figure, clear of each other."""
    assert figure.get_layout_engine() is None
    renderer = figure.canvas.get_renderer()
    page = figure.bbox
    boxes = [(f"axes {n}", ax.get_tightbbox(renderer)) for n, ax in enumerate(figure.axes)]
    if figure._suptitle is not None:
        boxes.append(("title", figure._suptitle.get_window_extent(renderer)))
    for name, box in boxes:
        assert page.x0 <= box.x0 and box.x1 <= page.x1, f"{name} clipped left/right: {box}"
        assert page.y0 <= box.y0 and box.y1 <= page.y1, f"{name} clipped top/bottom: {box}"
    for first, (name, box) in enumerate(boxes):
        for other, other_box in boxes[first + 1 :]:
            assert not box.overlaps(other_box), f"{name} overlaps {other}"


def glide(nodes: int = 150, offset: float = 0.0):
    """A thesis-like Step-7 trajectory (SI units): heading 280.45 -> 280.15 deg (tick labels
    of six characters), longitude 166.2 -> 167.8 deg, flight-path angle 0 -> -90 deg."""
    from hgvmodel.trajectory import Trajectory

    time = np.linspace(0.0, 327.8, nodes)
    s = time / time[-1]
    degrees = np.radians
    states = {
        "altitude": 66e3 - 56e3 * s + offset,
        "longitude": degrees(166.2 + 1.6 * np.sqrt(s)),
        "latitude": degrees(16.6 - 7.9 * np.sqrt(s)),
        "speed": 7900.0 * (1.0 - s) ** 2 + 100.0,
        "flight_path_angle": degrees(-90.0 * s**3),
        "heading": degrees(280.45 - 0.3 * np.sqrt(s)),
    }
    return Trajectory(time=time, states=states, controls={"bank": 0.0 * s})


def test_verification_figure_has_fixed_margins_and_nothing_clipped(tmp_path, saved):
    path = plotting.plot_verification(
        glide(), glide(offset=30.0), tmp_path / "v.png", title="step7 sutton_graves: collocation"
    )
    assert_png(path, 1320, 780)  # 11 x 6.5 in at 120 dpi
    (figure,) = saved
    assert len(figure.axes) == 6
    assert_laid_out(figure)


@pytest.mark.parametrize("title", [None, "Mesh convergence"])
@pytest.mark.parametrize("cases", [["unconstrained"], ["step 3", "heat-limited"]])
def test_mesh_convergence_figure_has_fixed_margins_and_nothing_clipped(
    tmp_path, saved, cases, title
):
    rows = [
        {
            "case": case,
            "elements": elements,
            "objective": -0.59 - 1e-4 * elements / 25,  # tick labels of 8 characters
            "max_state_error": 1e-3 / elements**2,
            "max_element_error": 1e-4 / elements**3,
        }
        for case in cases
        for elements in (25, 50, 100)
    ]
    plotting.plot_mesh_convergence(pd.DataFrame(rows), tmp_path / "m.png", title=title)
    (figure,) = saved
    assert len(figure.axes) == 2 * len(cases)
    assert_laid_out(figure)


def test_one_axes_figures_are_laid_out_too(tmp_path, saved):
    plotting.plot_profiles_by_step(steps(), "heat_rate_chapman_kW_m2", tmp_path / "p.png")
    (figure,) = saved
    assert_laid_out(figure)


def test_grid_margins_leave_room_for_the_axes():
    from matplotlib.figure import Figure

    from hgvmodel.analysis.canvas import grid_margins

    figure = Figure(figsize=(10.0, 4.0))
    grid_margins(figure, 2, 3, left=1.0, right=0.5, bottom=0.5, top=0.5, wgap=1.0, hgap=0.5)
    axes = figure.subplots(2, 3)
    width, height = figure.get_size_inches()
    first, last = axes[0, 0].get_position(), axes[-1, -1].get_position()
    assert first.x0 * width == pytest.approx(1.0) and (1 - first.y1) * height == pytest.approx(0.5)
    assert (1 - last.x1) * width == pytest.approx(0.5) and last.y0 * height == pytest.approx(0.5)
    gap = (axes[0, 1].get_position().x0 - first.x1) * width
    assert gap == pytest.approx(1.0)  # each axes (10 - 1.5 - 2) / 3 in wide
    assert first.width * width == pytest.approx((10.0 - 1.5 - 2.0) / 3)
    with pytest.raises(ValueError, match="no room"):
        grid_margins(figure, 1, 1, left=6.0, right=6.0, bottom=0.5, top=0.5, wgap=0, hgap=0)


def test_png_is_rgb_of_the_drawn_pixels(tmp_path):
    """save_figure writes what savefig would draw: the same pixels (alpha, all opaque, dropped)."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from PIL import Image

    from hgvmodel.analysis.canvas import save_figure

    figure = Figure(figsize=(3.0, 2.0), dpi=100)
    FigureCanvasAgg(figure)
    figure.add_subplot().plot([0, 1, 2], [2, 0, 1], label="line")
    figure.axes[0].legend()
    reference = io.BytesIO()
    figure.savefig(reference, format="png")
    path = save_figure(figure, tmp_path / "f.png")
    written, expected = Image.open(path), Image.open(reference)
    assert written.mode == "RGB" and written.size == expected.size == (300, 200)
    assert np.array_equal(np.asarray(written), np.asarray(expected.convert("RGB")))
    assert np.asarray(expected)[..., 3].min() == 255  # nothing was transparent
