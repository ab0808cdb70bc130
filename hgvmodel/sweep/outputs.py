"""A sweep's files, each written atomically (temporary file, then rename).

Per point, in ``OUT/points/<point>/``: ``solution.json`` (the step store's document: full
solution, checksum and key), ``trajectory.parquet`` (the trajectory table in display units)
and, last, ``row.json`` (the point's summary row and key). ``row.json`` vouches for the
point: a rerun reuses a point whose ``row.json`` has the key the point has now.
Then ``OUT/sweep.parquet`` and ``OUT/sweep.csv`` (one row per point) and ``OUT/sweep.json``
(the manifest).
"""

from __future__ import annotations

import json
import math
import platform
import sys
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np
import pandas as pd

from hgvmodel.continuation.store import StepStore
from hgvmodel.storage import atomic_write_bytes, atomic_write_csv, atomic_write_json
from hgvmodel.storage import atomic_write_text as write_text
from hgvmodel.sweep.tasks import PointResult, parquet_bytes, read_parquet_bytes

ROW_FILE = "row.json"
TRAJECTORY_FILE = "trajectory.parquet"


def _plain(value):
    """NumPy scalars as Python numbers (for JSON)."""
    if isinstance(value, np.generic):
        return value.item()
    return str(value)


class PointStore(StepStore):
    """The stored points of a sweep, one folder per point name under ``folder``."""

    def step_folder(self, index: int, name: str) -> Path:
        return self.folder / name

    def save_point(self, result: PointResult) -> None:
        """Trajectory, stored step, then (vouching for both) the row."""
        folder = self.step_folder(result.index, result.name)
        if result.trajectory is not None:
            atomic_write_bytes(folder / TRAJECTORY_FILE, result.trajectory)
        if result.document is None:
            return  # skipped (its seed failed): nothing to reuse
        self.save_document(result.index, result.name, result.document)
        record = {"key": result.key, "row": result.row}
        write_text(folder / ROW_FILE, json.dumps(record, default=_plain))

    def stored_row(self, name: str, key: str | None) -> dict | None:
        """The row of point ``name`` if it was stored with ``key`` (and not ``fresh``; never
        for ``key=None``, a point that is not resumable)."""
        path = self.folder / name / ROW_FILE
        if self.fresh or key is None or not path.exists():
            return None
        try:
            record = json.loads(path.read_text())
        except (OSError, ValueError):
            return None
        if not isinstance(record, dict) or record.get("key") != key:
            return None
        row = record.get("row")
        if not isinstance(row, dict):
            return None
        row["resumed"] = True
        return row

    def trajectory(self, name: str) -> pd.DataFrame | None:
        """Point ``name``'s stored trajectory table, if any."""
        path = self.folder / name / TRAJECTORY_FILE
        return read_parquet_bytes(path.read_bytes()) if path.exists() else None

    def forget(self, name: str) -> None:
        """Drop a point's row (its solution could not be used: the point is recomputed)."""
        (self.folder / name / ROW_FILE).unlink(missing_ok=True)


def table(rows: list[dict]) -> pd.DataFrame:
    """One row per point, in point order (columns in the order they first appear)."""
    frame = pd.DataFrame(rows)
    for column in frame.columns:  # object columns of numbers and None: NaN for Parquet
        if frame[column].dtype == object:
            values = [v for v in frame[column] if v is not None and not _is_nan(v)]
            if values and all(
                isinstance(v, int | float) and not isinstance(v, bool) for v in values
            ):
                frame[column] = pd.to_numeric(frame[column], errors="coerce")
    return frame


def _is_nan(value) -> bool:
    return isinstance(value, float) and math.isnan(value)


def write_table(out: Path, frame: pd.DataFrame) -> None:
    atomic_write_bytes(out / "sweep.parquet", parquet_bytes(frame))
    atomic_write_csv(out / "sweep.csv", frame)


def versions() -> dict[str, str]:
    found = {"python": sys.version.split()[0], "platform": platform.platform()}
    for package in ("hgvmodel", "pyomo", "numpy", "pandas", "distributed", "pyarrow", "cyipopt"):
        try:
            found[package] = version(package)
        except PackageNotFoundError:
            continue
    return found


def write_manifest(out: Path, manifest: dict) -> None:
    atomic_write_json(out / "sweep.json", {**manifest, "versions": versions()})
