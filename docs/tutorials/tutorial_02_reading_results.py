"""
Reading results: trajectory tables and a study's files
======================================================

Every solution hgvmodel produces becomes a :mod:`pandas` table: one row per collocation
node, states and controls in display units, and the quantities derived from them (dynamic
pressure, normal load, the heat rate, heat load and wall temperature of every registered
heating model). A study writes the same tables to disk, with one summary row per step.
This tutorial reads both, on Betts' Space Shuttle reentry (maximum crossrange, *Practical
Methods for Optimal Control*, Example 6.1) on a coarse mesh.
"""

# %%
# A trajectory as a DataFrame
# ---------------------------
#
# ``hgvmodel_studies.shuttle`` (the module behind ``hgv study shuttle``) defines the
# problem in SI units: the vehicle with its angle-of-attack-dependent CL and CD, Betts'
# Earth, bounds and boundary conditions. Its default first guess (states linear between the
# fixed ends, bank 0, angle of attack at the maximum lift-to-drag ratio) converges without
# a propagated seed. :func:`~hgvmodel.trajectory_frame` turns the solved
# :class:`~hgvmodel.Trajectory` (SI arrays) into the table.

import shutil
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from hgvmodel_studies import shuttle

import hgvmodel

problem = shuttle.problem("unconstrained", elements=20)
model = hgvmodel.build_model(problem)
result = hgvmodel.solve(model)
print(result)
trajectory = hgvmodel.trajectory_from_model(model)
frame = hgvmodel.trajectory_frame(trajectory, problem.vehicle, problem.planet)
print(f"{len(frame)} rows (nodes) x {len(frame.columns)} columns")

# %%
# Columns and units
# -----------------
#
# Each column name ends in its unit: ``_s``, ``_km``, ``_deg``, ``_km_s``, ``_kg_m3``,
# ``_kPa``, ``_m_s2``, ``_kg_m_s2``, ``_kW_m2``, ``_MJ_m2``, ``_K``. States first (altitude,
# longitude, latitude, speed, flight-path angle, heading), then the controls (bank, angle of
# attack), then density, dynamic pressure, V²ρ, the normal load and the drag and gravity
# terms of the speed equation, and for every heating model that applies to the vehicle its
# heat rate, the heat load integrated from the start with the collocation quadrature, and
# the radiative-equilibrium wall temperature. The shuttle has no nose radius, so only the
# models that do not need one appear (Betts' own ``shuttle`` model and ``eckert``).

for column in frame.columns:
    print(column)

# %%
print(frame[["time_s", "altitude_km", "speed_km_s", "bank_deg", "angle_of_attack_deg"]].head())

# %%
# The peak heat rate and where it occurs
# --------------------------------------
#
# Ordinary pandas: the largest value of a column, the row it is in, and the state there.

rate = frame["heat_rate_shuttle_kW_m2"]
peak = frame.loc[rate.idxmax()]
print(f"peak heat rate {rate.max():.1f} kW/m^2 at t = {peak.time_s:.1f} s,")
print(f"  altitude {peak.altitude_km:.2f} km, speed {peak.speed_km_s:.3f} km/s")
print(f"heat load at the end {frame['heat_load_shuttle_MJ_m2'].iloc[-1]:.1f} MJ/m^2")
print(f"Betts' limit, 70 BTU/ft^2/s = {shuttle.HEAT_LIMIT.maximum / 1e3:.1f} kW/m^2, exceeded")
above = frame[rate > shuttle.HEAT_LIMIT.maximum / 1e3]
print(f"  from t = {above.time_s.min():.0f} s to t = {above.time_s.max():.0f} s (nodes)")

# %%
# The largest heat rate within altitude bands, with :func:`pandas.cut` and ``groupby``:

bands = pd.cut(frame["altitude_km"], bins=np.arange(20.0, 90.0, 10.0))
print(frame.groupby(bands, observed=True)["heat_rate_shuttle_kW_m2"].max().round(1))

# %%
# Resampling on a uniform time grid
# ---------------------------------
#
# The nodes are Radau collocation points, unevenly spaced in time (three per element,
# plus the element ends). For a table at fixed intervals, or to line up two solutions on
# one time axis, put the nodes and the grid on one index and interpolate along it. This is
# linear interpolation between nodes, not the collocation polynomial: fine for tables and
# plots, not for checking constraints between nodes (the summary of a study reports the
# worst violation between nodes from the re-propagated trajectory).

spacing = np.diff(frame["time_s"])
print(f"node spacing {spacing.min():.1f} s to {spacing.max():.1f} s")
grid = np.arange(0.0, frame["time_s"].iloc[-1], 250.0)
by_time = frame.set_index("time_s")
uniform = by_time.reindex(by_time.index.union(grid)).interpolate(method="index").loc[grid]
print(uniform[["altitude_km", "speed_km_s", "heat_rate_shuttle_kW_m2"]].round(3))

# %%
# Figures
# -------
#
# The table plots directly; here the heat rate and the speed-altitude profile, coloured by
# the heat rate.

fig, (left, right) = plt.subplots(1, 2, figsize=(11, 3.8), layout="constrained")
left.plot(frame["time_s"], rate, ".-", label="collocation nodes")
left.axhline(shuttle.HEAT_LIMIT.maximum / 1e3, color="k", ls=":", label="Betts' 70 BTU/ft²/s")
left.set(xlabel="time [s]", ylabel="heat rate, shuttle model [kW/m²]")
left.legend()
points = right.scatter(frame["speed_km_s"], frame["altitude_km"], c=rate, s=14)
fig.colorbar(points, ax=right, label="heat rate [kW/m²]")
right.set(xlabel="speed [km/s]", ylabel="altitude [km]")
plt.show()

# %%
# A study's files
# ---------------
#
# :func:`~hgvmodel.run_study` runs a :class:`~hgvmodel.Study` (here the shuttle study's two
# steps: the unconstrained case, then Betts' heat limit by continuation) and writes its
# folder, exactly as ``hgv study shuttle --case heat-limited --out OUT`` does. Figures are
# switched off to keep this short.

out = Path(tempfile.mkdtemp(prefix="hgv-tutorial-"))
study = hgvmodel.run_study(
    shuttle.study(case="heat-limited", elements=20), out, figures=False, progress=None
)
print(study)
for path in sorted(out.rglob("*")):
    if path.is_file():
        print(path.relative_to(out))

# %%
# ``summary.csv`` has one row per step: status, IPOPT iterations, wall time, flight time,
# ranges, peak heat rate and heat load of every heating model, the path constraints' margins
# and the re-propagation check (``verified``, ``verify_max_state_error``).

summary = pd.read_csv(out / "summary.csv")
columns = [
    "name",
    "status",
    "iterations",
    "model",
    "flight_time_s",
    "final_latitude_deg",
    "peak_heat_rate_shuttle_kW_m2",
    "verified",
    "verify_max_state_error",
]
print(summary[columns].to_string(index=False))

# %%
# The study's own comparison with Betts' published optimum is one more table:

comparison = pd.read_csv(out / "tables" / "betts_comparison.csv")
columns = [
    "case",
    "mesh",
    "final_latitude_deg",
    "betts_final_latitude_deg",
    "final_time_s",
    "betts_final_time_s",
]
print(comparison[columns].to_string(index=False))

# %%
# Each step's trajectory is stored as Parquet and CSV, the same table as
# :func:`~hgvmodel.trajectory_frame` gives; the study's unconstrained step is the problem
# solved above, so its table matches ours.

stored = pd.read_parquet(out / "steps" / "00_unconstrained" / "trajectory.parquet")
limited = pd.read_parquet(out / "steps" / "01_heat_limited" / "trajectory.parquet")
same = np.allclose(stored["heat_rate_shuttle_kW_m2"], rate, rtol=1e-6)
print(f"stored unconstrained table equals the one above: {same}")

fig, ax = plt.subplots(figsize=(6.5, 3.6), layout="constrained")
for table, label in ((stored, "unconstrained"), (limited, "heat-limited (continuation)")):
    ax.plot(table["time_s"], table["heat_rate_shuttle_kW_m2"], ".-", label=label)
ax.axhline(shuttle.HEAT_LIMIT.maximum / 1e3, color="k", ls=":", label="limit")
ax.set(xlabel="time [s]", ylabel="heat rate [kW/m²]")
ax.legend()
plt.show()

shutil.rmtree(out)
