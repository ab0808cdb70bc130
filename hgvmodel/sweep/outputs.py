"""A sweep's files, each written atomically (temporary file, then rename).

Per point, in ``OUT/points/<point>/``: ``solution.json`` (the step store's record: full
solution and key), ``trajectory.parquet`` and ``trajectory.csv`` (the trajectory table in
display units) and, last, ``row.json``: a record (:mod:`hgvmodel.records`) of the point's
summary row and key that vouches for the other three. A rerun reuses a point whose
``row.json`` has the key the point has now and matches, and whose every vouched file matches
its SHA-256; an edited, truncated or garbage file is reported
(:class:`~hgvmodel.errors.StoredTableWarning`, naming the file) and the point recomputed.
Then ``OUT/sweep.parquet`` and ``OUT/sweep.csv`` (one row per point) and ``OUT/sweep.json``
(the manifest record, vouching for both tables).
"""

from __future__ import annotations

import math
import platform
import sys
import warnings
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import pandas as pd

from hgvmodel.continuation.store import StepStore
from hgvmodel.errors import StoredTableWarning
from hgvmodel.records import DamagedRecord, read_record, write_record
from hgvmodel.storage import (
    atomic_write_bytes,
    checked_bytes,
    checksum,
    csv_bytes,
    parquet_bytes,
    read_parquet_bytes,
)
from hgvmodel.sweep.tasks import PointResult

ROW_FILE = "row.json"
SOLUTION_FILE = "solution.json"
TRAJECTORY_FILE = "trajectory.parquet"
#: The record of ``row.json``: the point's row and key, vouching for its other files.
ROW_RECORD, ROW_FORMAT = "point", 3
#: The record of ``sweep.json``.
MANIFEST_RECORD, MANIFEST_FORMAT = "sweep manifest", 1


def _damaged(path: Path, why: str) -> None:
    warnings.warn(
        f"stored table {path} {why}; recomputing the point", StoredTableWarning, stacklevel=3
    )


class PointStore(StepStore):
    """The stored points of a sweep, one folder per point name under ``folder``."""

    def step_folder(self, index: int, name: str) -> Path:
        return self.folder / name

    def save_point(self, result: PointResult) -> None:
        """Trajectory, stored step, then (vouching for them) the row."""
        folder = self.step_folder(result.index, result.name)
        files = {}
        for name, data in (result.trajectory or {}).items():
            atomic_write_bytes(folder / name, data)
            files[name] = checksum(data)
        if result.document is None:
            return  # skipped (its seed failed): nothing to reuse
        self.save_document(result.index, result.name, result.document)
        files[SOLUTION_FILE] = checksum(result.document.encode("utf-8"))
        payload = {"key": result.key, "row": result.row}
        write_record(folder / ROW_FILE, ROW_RECORD, ROW_FORMAT, payload, files)

    def _record(self, name: str):
        """Point ``name``'s row record if present and intact, else ``None`` (with a warning
        if it is damaged)."""
        path = self.folder / name / ROW_FILE
        try:
            record = read_record(path, ROW_RECORD, ROW_FORMAT)
            if record is not None and not isinstance(record.payload.get("row"), dict):
                raise DamagedRecord("has no row")
        except DamagedRecord as error:
            _damaged(path, f"is unreadable ({error})")
            return None
        return record

    def stored_row(self, name: str, key: str | None) -> dict | None:
        """The row of point ``name`` if it was stored with ``key`` (and not ``fresh``; never
        for ``key=None``, a point that is not resumable) and it and every file it vouches
        for (its solution and trajectory) are intact."""
        if self.fresh or key is None:
            return None
        record = self._record(name)
        if record is None or record.payload.get("key") != key:
            return None
        for file, digest in record.files.items():
            if self._vouched(name, file, digest) is None:
                return None
        row = record.payload["row"]
        row["resumed"] = True
        return row

    def _vouched(self, name: str, file: str, digest: str) -> bytes | None:
        path = self.folder / name / file
        return checked_bytes(path, digest, ROW_FILE, "recomputing the point")

    def trajectory(self, name: str) -> pd.DataFrame | None:
        """Point ``name``'s stored trajectory table, if any (and intact)."""
        record = self._record(name)
        digest = record.files.get(TRAJECTORY_FILE) if record is not None else None
        if digest is None:
            return None
        data = self._vouched(name, TRAJECTORY_FILE, digest)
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
    """The Python version, the platform and the installed version of each package a sweep's
    results depend on (those not installed are left out), for the manifest."""
    found = {"python": sys.version.split()[0], "platform": platform.platform()}
    for package in ("hgvmodel", "pyomo", "numpy", "pandas", "distributed", "pyarrow", "cyipopt"):
        try:
            found[package] = version(package)
        except PackageNotFoundError:
            continue
    return found


def write_manifest(out: Path, manifest: dict, checksums: dict[str, str]) -> None:
    """``OUT/sweep.json``: the manifest record, vouching for the tables in ``checksums``."""
    payload = {**manifest, "versions": versions()}
    path = out / "sweep.json"
    write_record(path, MANIFEST_RECORD, MANIFEST_FORMAT, payload, checksums, indent=2)
