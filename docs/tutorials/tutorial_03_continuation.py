"""
Continuation: tightening a heat-rate limit step by step
=======================================================

A path constraint makes a problem harder for IPOPT: besides the control, it has to find
where the limit is active, and from a guess far from the optimum that takes many
iterations. Continuation solves an easier problem first and seeds each harder one with the
solution (and the multipliers) of the one before.
:class:`~hgvmodel.ContinuationManager` runs such a chain: here Betts' Space Shuttle
reentry (maximum crossrange) without a limit, then with the leading-edge heat rate of
Betts' model limited to 1000, 900, 800, 700 and 600 kW/m², each step seeded by the previous
one; the same problems solved cold from the default guess are the comparison.
"""

# %%
# The chain
# ---------
#
# A :class:`~hgvmodel.Solve` step gives either a whole problem (the first) or only the
# ``changes`` from its seed's problem (the later ones: here the path constraints). Seeds
# default to the step before. When only a limit changes, the manager solves the seed's own
# model with the new limit (``model reused`` below; a clone when the seed seeds more than
# one step) and warm-starts IPOPT with the seed's multipliers; adding the first
# :class:`~hgvmodel.HeatRateLimit` changes the model's structure, so that step builds a new
# model, initialized from the seed's solution, and still carries the multipliers over.

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from hgvmodel_studies import shuttle

import hgvmodel
from hgvmodel import ContinuationManager, HeatRateLimit, Solve

base = shuttle.problem("unconstrained", elements=20)
limits_kW_m2 = (1000.0, 900.0, 800.0, 700.0, 600.0)


def limit(kW_m2: float) -> HeatRateLimit:
    """Betts' leading-edge heat rate (the ``shuttle`` heating plugin) at most ``kW_m2``."""
    return HeatRateLimit(model="shuttle", maximum=kW_m2 * 1e3, minimum=0.0)


steps = [Solve(name="unconstrained", problem=base)] + [
    Solve(name=f"q <= {q:.0f} kW/m^2", changes={"path_constraints": (limit(q),)})
    for q in limits_kW_m2
]
manager = ContinuationManager(progress=None)
outcomes = manager.run(steps)
for outcome in outcomes:
    print(outcome)

# %%
# Each step's solution is a trajectory of the equations of motion: the manager does not
# re-propagate (a study does that for every step, after the run), so check it here with
# :func:`~hgvmodel.verify`.

rows = []
for outcome in outcomes:
    check = hgvmodel.verify(outcome.trajectory, outcome.vehicle, outcome.planet)
    frame = hgvmodel.trajectory_frame(outcome.trajectory, outcome.vehicle, outcome.planet)
    rows.append(
        {
            "step": outcome.name,
            "status": str(outcome.status),
            "model": str(outcome.model_origin),
            "iterations": outcome.solve.iterations,
            "peak q [kW/m^2]": frame["heat_rate_shuttle_kW_m2"].max(),
            "final latitude [deg]": np.degrees(outcome.trajectory.final_state()["latitude"]),
            "flight time [s]": outcome.trajectory.final_time,
            "re-propagation error": check.max_state_error,
        }
    )
chain = pd.DataFrame(rows)
print(chain.to_string(index=False, float_format="{:.4g}".format))

# %%
# Every limit is active (the peak equals the limit) and costs crossrange: Betts' 70
# BTU/ft²/s is 795 kW/m², where his optimum is 30.6255°.
#
# Cold starts
# -----------
#
# The same limited problems, each built anew from the default guess (states linear between
# the fixed ends, bank 0, angle of attack at the maximum lift-to-drag ratio: the guess the
# unconstrained step started from) and solved with :func:`hgvmodel.solve`, which verifies.

cold = []
for q in limits_kW_m2:
    model = hgvmodel.build_model(base.with_constraint(limit(q)))
    result = hgvmodel.solve(model)
    final = hgvmodel.trajectory_from_model(model).final_state()
    cold.append(
        {
            "limit [kW/m^2]": q,
            "status": str(result.status),
            "cold iterations": result.iterations,
            "final latitude [deg]": np.degrees(final["latitude"]),
            "verified": result.verified,
        }
    )
cold = pd.DataFrame(cold)
cold.insert(3, "continuation iterations", chain["iterations"].iloc[1:].to_numpy())
cold["difference from continuation [deg]"] = (
    cold["final latitude [deg]"] - chain["final latitude [deg]"].iloc[1:].to_numpy()
)
print(cold.to_string(index=False, float_format="{:.4g}".format))

# %%
# Both reach the same optima; the continuation steps take a fraction of the iterations, and
# the cold starts grow harder as the limit falls, while the seeded steps do not (a seed is
# already close to the next, lower limit's optimum). Over the whole chain:

print(f"continuation, all six steps: {chain['iterations'].sum()} IPOPT iterations")
print(f"cold starts of the five limited problems: {cold['cold iterations'].sum()} IPOPT iterations")

fig, ax = plt.subplots(figsize=(6.5, 3.6), layout="constrained")
ax.plot(limits_kW_m2, cold["cold iterations"], "o-", label="cold start (default guess)")
ax.plot(limits_kW_m2, cold["continuation iterations"], "s-", label="continuation step")
ax.set(xlabel="heat-rate limit [kW/m²]", ylabel="IPOPT iterations", ylim=(0, None))
ax.invert_xaxis()
ax.legend()
plt.show()

# %%
# Heat-rate histories
# -------------------
#
# Each limit flattens the heat-rate pulse into an arc on the limit; the lower the limit,
# the longer the arc. On it the vehicle flies higher at the same speed (Betts' heat rate
# grows with the square root of the density and the speed to the power 3.07), which the
# speed-altitude profiles show above 5 km/s.

for outcome, q in zip(outcomes[1:], limits_kW_m2, strict=True):
    frame = hgvmodel.trajectory_frame(outcome.trajectory, outcome.vehicle, outcome.planet)
    arc = frame[frame["heat_rate_shuttle_kW_m2"] >= 0.999 * q]
    print(
        f"{outcome.name}: on the limit at {len(arc)} of {len(frame)} nodes, "
        f"t = {arc.time_s.min():.0f} s to {arc.time_s.max():.0f} s"
    )

fig, (left, right) = plt.subplots(1, 2, figsize=(11, 3.8), layout="constrained")
for outcome in outcomes:
    frame = hgvmodel.trajectory_frame(outcome.trajectory, outcome.vehicle, outcome.planet)
    left.plot(frame["time_s"], frame["heat_rate_shuttle_kW_m2"], label=outcome.name)
    right.plot(frame["speed_km_s"], frame["altitude_km"], label=outcome.name)
left.set(xlabel="time [s]", ylabel="heat rate, shuttle model [kW/m²]")
right.set(xlabel="speed [km/s]", ylabel="altitude [km]")
left.legend(fontsize="small")
plt.show()

# %%
# The same chain as a study
# -------------------------
#
# A :class:`~hgvmodel.Study` is a named tuple of such steps; :func:`~hgvmodel.run_study`
# runs it, stores every step (a rerun loads the stored steps whose configuration is
# unchanged), re-propagates each one and writes the summary, the trajectory tables and the
# figures. The shuttle study (``hgv study shuttle``) is the two-step version of this chain:
# the unconstrained case, then Betts' limit.
