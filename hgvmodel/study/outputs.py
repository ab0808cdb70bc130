"""A study's files: step tables, the analyses' tables (with the key that vouches for them)
and the manifest, each written atomically (the figures and the report:
:mod:`hgvmodel.study.products`).

Integrity: ``tables/analyses.json`` records the SHA-256 of every analysis table and a
checksum of itself, and ``manifest.json`` the SHA-256 of every table the run wrote
(``summary.csv``, ``tables/*.csv``, ``steps/*/trajectory.csv``). A table that is read back
-- the analyses' cache, the summary a partial ``--steps`` run merges into -- is used only if
it matches: an edited, truncated or garbage table is reported
(:class:`~hgvmodel.errors.StoredTableWarning`, naming the file) and recomputed.
"""

from __future__ import annotations

import io
import json
import platform
import sys
import warnings
from functools import cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import TYPE_CHECKING

from hgvmodel.analysis.verification import VERIFY_TOLERANCE
from hgvmodel.continuation.store import StepStore
from hgvmodel.errors import StoredTableWarning
from hgvmodel.storage import (
    atomic_write_bytes,
    atomic_write_json,
    checked_bytes,
    checksum,
    csv_bytes,
)
from hgvmodel.study.definition import StudyResult

#: Format of ``tables/analyses.json``: 2 records the tables' checksums and its own.
ANALYSES_FORMAT = 2

if TYPE_CHECKING:
    import pandas as pd


def load_pandas() -> None:
    """Import what the summary and the trajectory tables are built with (e.g. in a worker
    that will build them, while others solve)."""
    import pandas  # noqa: F401


def write_table(path: Path, frame: pd.DataFrame) -> str:
    """``frame`` as CSV at ``path`` (atomically); the SHA-256 of what was written."""
    return write_encoded(path, csv_bytes(frame))


def write_encoded(path: Path, data: bytes) -> str:
    """A table already encoded (:func:`csv_bytes`) at ``path`` (atomically); its SHA-256."""
    atomic_write_bytes(path, data)
    return checksum(data)


def write_steps(
    result: StudyResult, store: StepStore, encoded: dict[str, bytes] | None = None
) -> dict[str, str]:
    """Every step's trajectory table, beside its stored solution; ``{path relative to the
    store's parent: SHA-256}``. ``encoded``: tables already encoded as CSV (:func:`csv_bytes`
    of the frame, by name), written as they are."""
    written = {}
    for outcome in result.outcomes:
        if outcome.name in result.frames:
            path = store.step_folder(outcome.index, outcome.name) / "trajectory.csv"
            data = (encoded or {}).get(outcome.name)
            if data is None:
                digest = write_table(path, result.frames[outcome.name])
            else:
                digest = write_encoded(path, data)
            written[path.relative_to(store.folder.parent).as_posix()] = digest
    return written


def _record_checksum(payload: dict) -> str:
    return checksum(json.dumps(payload, sort_keys=True).encode())


def store_analyses(out: Path, key: str, tables: dict[str, pd.DataFrame]) -> dict[str, str]:
    """The analyses' tables, then (last, so it vouches for them) their key and checksums;
    ``{tables/<name>.csv: SHA-256}``."""
    digests = {name: write_table(out / "tables" / f"{name}.csv", t) for name, t in tables.items()}
    payload = {"key": key, "tables": digests}
    record = {"format": ANALYSES_FORMAT, "checksum": _record_checksum(payload), "payload": payload}
    atomic_write_json(out / "tables" / "analyses.json", record)
    return {f"tables/{name}.csv": digest for name, digest in digests.items()}


def _damaged(path: Path, why: str) -> None:
    warnings.warn(
        f"stored table {path} {why}; recomputing the analyses", StoredTableWarning, stacklevel=3
    )


def load_analyses(out: Path, key: str) -> dict[str, pd.DataFrame] | None:
    """Tables of an earlier run of the same analyses on the same steps, if intact: the
    record's own checksum and every table's must match (else a
    :class:`~hgvmodel.errors.StoredTableWarning` naming the file, and ``None``)."""
    import pandas as pd

    path = out / "tables" / "analyses.json"
    if not path.exists():
        return None
    try:
        record = json.loads(path.read_text())
        payload = record["payload"]
        if record.get("format") != ANALYSES_FORMAT:
            raise ValueError(
                f"format {record.get('format')!r}, this hgvmodel reads {ANALYSES_FORMAT}"
            )
        if _record_checksum(payload) != record.get("checksum"):
            raise ValueError("checksum mismatch")
        if payload["key"] != key:
            return None  # other steps or analyses: recompute silently
        digests = dict(payload["tables"])
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as error:
        _damaged(path, f"is unreadable ({type(error).__name__}: {error})")
        return None
    tables = {}
    for name, digest in digests.items():
        data = checked_bytes(
            out / "tables" / f"{name}.csv", digest, path, "recomputing the analyses"
        )
        if data is None:
            return None
        tables[name] = pd.read_csv(io.BytesIO(data))
    return tables


@cache  # read from the installed metadata once per process (~10 ms; a manifest is written twice)
def _versions() -> dict[str, str]:
    versions = {"python": sys.version.split()[0], "platform": platform.platform()}
    for package in (
        "hgvmodel",
        "pyomo",
        "numpy",
        "scipy",
        "pandas",
        "matplotlib",
        "cyipopt-wheels",
        "cyipopt",
        "casadi",  # its IPOPT and MUMPS, where cyipopt was built against them
    ):
        try:
            versions[package] = version(package)
        except PackageNotFoundError:
            continue
    return versions


def manifest(
    result: StudyResult,
    steps: str | None,
    figures: bool,
    max_solve_seconds: float | None = None,
    checksums: dict[str, str] | None = None,
) -> dict:
    """The run's record; ``checksums``: ``{table path relative to OUT: SHA-256}`` of the
    tables it wrote (``summary.csv`` among them)."""
    study = result.study
    return {
        "study": study.name,
        "description": study.description,
        "steps_selected": steps or "all",
        "figures": figures,
        "max_solve_seconds": max_solve_seconds,
        "configuration": study.configuration,
        "solver_options": study.solver.ipopt_options(warm=False),
        "steps": [
            {
                "index": outcome.index,
                "number": outcome.number,
                "name": outcome.name,
                "seed": outcome.seed,
                "status": outcome.status_text,
                "model": outcome.model_origin,
                "resumed": outcome.resumed,
                "attempts": outcome.attempts,
                "iterations": outcome.solve.iterations if outcome.solve else 0,
                "wall_time_s": outcome.wall_time_s,
                "verified": _verified(result, outcome.name),
                "problem": repr(outcome.problem) if outcome.problem else None,
            }
            for outcome in result.outcomes
        ],
        "versions": dict(_versions()),
        "timings_s": result.timings,
        "executor": result.executor,
        "succeeded": result.succeeded,
        "verify_tolerance": VERIFY_TOLERANCE,
        "unverified": result.unverified,
        "checksums": dict(sorted((checksums or {}).items())),
    }


def _verified(result: StudyResult, name: str) -> bool | None:
    check = result.verifications.get(name)
    return None if check is None else check.verified


def recorded_checksum(out: Path, name: str) -> str | None:
    """The SHA-256 that ``OUT/manifest.json`` records for table ``name`` (``None`` if the
    manifest or the entry is missing or unreadable)."""
    try:
        value = json.loads((out / "manifest.json").read_text())["checksums"][name]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return value if isinstance(value, str) else None


def merged_summary(
    path: Path, summary: pd.DataFrame, positions: dict[str, int], recorded: str | None = None
) -> pd.DataFrame:
    """``summary`` (a partial run's, e.g. ``--steps 0-1``) merged into the summary stored at
    ``path``: its rows replace the stored rows of the same steps, the other stored rows of
    the study's steps are kept, in the study's order. The stored summary is used only if it
    matches ``recorded``, the SHA-256 the manifest gives for it; a missing one leaves
    ``summary`` as it is, an edited or unreadable one too, with a
    :class:`~hgvmodel.errors.StoredTableWarning` (rerun without ``--steps`` to rebuild the
    other rows)."""
    import pandas as pd

    if not path.exists():
        return summary
    try:
        data = path.read_bytes()
        if recorded is None or checksum(data) != recorded:
            raise ValueError(
                "does not match the checksum in manifest.json"
                if recorded is not None
                else "has no checksum in manifest.json"
            )
        stored = pd.read_csv(io.BytesIO(data))
    except (OSError, ValueError) as error:
        warnings.warn(
            f"stored table {path} {error}: its rows of the steps not run now are dropped "
            "(rerun without --steps to rebuild them)",
            StoredTableWarning,
            stacklevel=2,
        )
        return summary
    if "name" not in stored or "name" not in summary:
        return summary
    kept = stored[~stored["name"].isin(summary["name"]) & stored["name"].isin(positions)]
    merged = pd.concat([kept, summary], ignore_index=True)
    order = merged["name"].map(positions).to_numpy().argsort(kind="stable")
    return merged.iloc[order].reset_index(drop=True)
