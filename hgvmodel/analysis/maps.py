"""Ground-track maps: trajectories over latitude and longitude, with no-fly zones and
waypoints."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hgvmodel.analysis.canvas import figure_axes
from hgvmodel.analysis.plotting import axis_label, nonempty_frames

if TYPE_CHECKING:
    import pandas as pd


def plot_ground_track(
    frames: Mapping[str, pd.DataFrame],
    out_path,
    *,
    zones: Sequence = (),
    planet_radius_m: float = 6.371e6,
    waypoints: Sequence[tuple[str, float, float]] = (),
    title: str = "Ground track",
    latitude_stretch: float = 1.0,
) -> Path:
    """Latitude vs longitude [deg] of several trajectories, with no-fly zones and waypoints.

    Parameters
    ----------
    frames : mapping of str to pandas.DataFrame
        Trajectory tables keyed by the legend label; circles mark each start.
    out_path : path-like
        PNG file to write.
    zones : sequence of :class:`~hgvmodel.constraints.NoFlyZone`
        Drawn as their circles (great-circle radius on the sphere of ``planet_radius_m``),
        hatched, labelled with their names.
    planet_radius_m : float
        The planet's radius [m], for the zones' circles.
    waypoints : sequence of (name, latitude [rad], longitude [rad])
        Marked with a cross and labelled.
    title : str
    latitude_stretch : float
        Drawn length of a degree of latitude over that of a degree of longitude (default 1:
        true shape near the equator); above 1 for a long, narrow track (the zones' circles
        become ellipses alike).

    Returns
    -------
    pathlib.Path
    """
    path = Path(out_path)
    with figure_axes(path, title, axis_label("longitude_deg"), axis_label("latitude_deg")) as ax:
        for key, frame in nonempty_frames(frames).items():
            (line,) = ax.plot(frame["longitude_deg"], frame["latitude_deg"], label=key)
            ax.plot(
                frame["longitude_deg"].iloc[0],
                frame["latitude_deg"].iloc[0],
                "o",
                color=line.get_color(),
            )
        for zone in zones:
            latitude, longitude = zone_circle(zone, planet_radius_m)
            ax.fill(
                np.degrees(longitude),
                np.degrees(latitude),
                color="tab:red",
                alpha=0.15,
                hatch="//",
                edgecolor="tab:red",
            )
            ax.annotate(
                zone.zone,
                (np.degrees(zone.longitude), np.degrees(zone.latitude)),
                ha="center",
                va="center",
                fontsize=8,
                color="tab:red",
            )
        for name, latitude, longitude in waypoints:
            ax.plot(np.degrees(longitude), np.degrees(latitude), "kx", markersize=8)
            ax.annotate(
                name,
                (np.degrees(longitude), np.degrees(latitude)),
                textcoords="offset points",
                xytext=(5, 5),
                fontsize=8,
            )
        ax.set_aspect(latitude_stretch, adjustable="datalim")
    return path


def zone_circle(zone, planet_radius_m: float, points: int = 181) -> tuple[np.ndarray, np.ndarray]:
    """``(latitude, longitude)`` [rad] of the points at the zone's great-circle radius from
    its centre (the direct geodesic problem on a sphere)."""
    angle = zone.radius_m / planet_radius_m
    azimuth = np.linspace(0.0, 2.0 * np.pi, points)
    latitude = np.arcsin(
        np.sin(zone.latitude) * np.cos(angle)
        + np.cos(zone.latitude) * np.sin(angle) * np.cos(azimuth)
    )
    longitude = zone.longitude + np.arctan2(
        np.sin(azimuth) * np.sin(angle) * np.cos(zone.latitude),
        np.cos(angle) - np.sin(zone.latitude) * np.sin(latitude),
    )
    return latitude, longitude
