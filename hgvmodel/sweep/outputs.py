"""A sweep's files, each written atomically (temporary file, then rename).

Per point, in ``OUT/points/<point>/``: ``solution.json`` (the step store's document: full
solution, checksum and key), ``trajectory.parquet`` (the trajectory table in display units)
and, last, ``row.json`` (the point's summary row and key, the SHA-256 of its trajectory
table and a checksum of itself). ``row.json`` vouches for the point: a rerun reuses a point
whose ``row.json`` has the key the point has now and matches its checksums; an edited,
truncated or garbage row or trajectory is reported
(:class:`~hgvmodel.errors.StoredTableWarning`, naming the file) and the point recomputed.
Then ``OUT/sweep.parquet`` and ``OUT/sweep.csv`` (one row per point) and ``OUT/sweep.json``
(the manifest, with the SHA-256 of both tables).
"""

from __future__ import annotations

import json
import math
import platform
import sys
import warnings
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np
import pandas as pd

from hgvmodel.continuation.store import StepStore
from hgvmodel.errors import StoredTableWarning
from hgvmodel.storage import (
    atomic_write_bytes,
    atomic_write_json,
    checked_bytes,
    checksum,
    csv_bytes,
)
from hgvmodel.storage import atomic_write_text as write_text
from hgvmodel.sweep.tasks import PointResult, parquet_bytes, read_parquet_bytes

ROW_FILE = "row.json"
TRAJECTORY_FILE = "trajectory.parquet"
#: Format of ``row.json``: 2 records the trajectory's SHA-256 and a checksum of the record.
ROW_FORMAT = 2


def _row_checksum(record: dict) -> str:
    """SHA-256 of a row record without its ``checksum`` (JSON, sorted keys)."""
    content = {k: v for k, v in record.items() if k != "checksum"}
    return checksum(json.dumps(content, sort_keys=True, default=_plain).encode())


def _damaged(path: Path, why: str) -> None:
    warnings.warn(
        f"stored table {path} {why}; recomputing the point", StoredTableWarning, stacklevel=3
    )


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
        record = {
            "format": ROW_FORMAT,
            "key": result.key,
            "row": json.loads(json.dumps(result.row, default=_plain)),
            "trajectory_sha256": None if result.trajectory is None else checksum(result.trajectory),
        }
        record["checksum"] = _row_checksum(record)
        write_text(folder / ROW_FILE, json.dumps(record))

    def _record(self, name: str) -> dict | None:
        """Point ``name``'s row record if present and intact (its own checksum and its
        trajectory's), else ``None`` (with a warning if it is damaged)."""
        path = self.folder / name / ROW_FILE
        if not path.exists():
            return None
        try:
            record = json.loads(path.read_text())
            if not isinstance(record, dict) or not isinstance(record.get("row"), dict):
                raise ValueError("not a row record")
            if record.get("format") != ROW_FORMAT:
                return None  # another hgvmodel version's point: recomputed (one per point)
            if _row_checksum(record) != record.get("checksum"):
                raise ValueError("checksum mismatch")
        except (OSError, ValueError) as error:
            _damaged(path, f"is unreadable ({type(error).__name__}: {error})")
            return None
        return record

    def stored_row(self, name: str, key: str | None) -> dict | None:
        """The row of point ``name`` if it was stored with ``key`` (and not ``fresh``; never
        for ``key=None``, a point that is not resumable) and it and its trajectory table are
        intact."""
        if self.fresh or key is None:
            return None
        record = self._record(name)
        if record is None or record.get("key") != key:
            return None
        digest = record.get("trajectory_sha256")
        if digest is not None and self._trajectory_bytes(name, digest) is None:
            return None
        row = record["row"]
        row["resumed"] = True
        return row

    def _trajectory_bytes(self, name: str, digest: str) -> bytes | None:
        path = self.folder / name / TRAJECTORY_FILE
        return checked_bytes(path, digest, ROW_FILE, "recomputing the point")

    def trajectory(self, name: str) -> pd.DataFrame | None:
        """Point ``name``'s stored trajectory table, if any (and intact)."""
        record = self._record(name)
        digest = record.get("trajectory_sha256") if record is not None else None
        if digest is None:
            return None
        data = self._trajectory_bytes(name, digest)
        return None if data is None else read_parquet_bytes(data)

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


def write_table(out: Path, frame: pd.DataFrame) -> dict[str, str]:
    """``OUT/sweep.parquet`` and ``OUT/sweep.csv``; ``{file name: SHA-256}``."""
    written = {}
    for name, data in (("sweep.parquet", parquet_bytes(frame)), ("sweep.csv", csv_bytes(frame))):
        atomic_write_bytes(out / name, data)
        written[name] = checksum(data)
    return written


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
