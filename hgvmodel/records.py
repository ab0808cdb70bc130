"""One checksummed record format for everything hgvmodel stores and later trusts.

A record is a JSON document::

    {"record": KIND, "format": N, "checksum": SHA-256, "payload": {...}, "files": {...}}

``payload`` is what the record says (a stored step's solution, a sweep point's summary row,
the key of an analysis' tables, a run's manifest); ``files`` names the files beside it that
it vouches for (relative path -> SHA-256: a point's ``solution.json`` and trajectory, the
analyses' tables, the tables a run wrote), and ``checksum`` is the SHA-256 of the canonical
JSON of ``kind``, ``format``, ``payload`` and ``files`` together. A record is written last,
after the files it vouches for, and atomically.

Reading one back (:func:`read_record`, :func:`decode_record`) checks all of it: a missing
file is ``None``; bad JSON, a missing field, a record of another kind or of another format
(another hgvmodel version's) or a wrong checksum raises :class:`DamagedRecord` naming what is
wrong, which callers report (naming the file) and then recompute what it held.
:func:`vouched_bytes` reads a file a record vouches for, checked against its SHA-256.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from hgvmodel.storage import atomic_write_text, checksum

#: The fields of every record.
FIELDS = ("record", "format", "checksum", "payload", "files")


class DamagedRecord(ValueError):
    """A stored record that cannot be trusted (the message says why)."""


@dataclass(frozen=True)
class Record:
    """A record read back and checked: its payload and the files it vouches for."""

    kind: str
    format: int
    payload: dict
    files: dict[str, str] = field(default_factory=dict)


def _digest(kind: str, version: int, payload: dict, files: dict[str, str]) -> str:
    content = {"record": kind, "format": version, "payload": payload, "files": files}
    return checksum(json.dumps(content, sort_keys=True, default=_plain).encode())


def _plain(value):
    """NumPy scalars as Python numbers, anything else as its text (for JSON)."""
    item = getattr(value, "item", None)
    if callable(item):
        return item()
    return str(value)


def encode_record(
    kind: str,
    version: int,
    payload: dict,
    files: dict[str, str] | None = None,
    *,
    indent: int | None = None,
) -> str:
    """The JSON text of a record (module docstring); the payload keeps its order (the
    checksum is taken over sorted keys). ``indent``: for a record people read (a manifest)."""
    files = dict(sorted((files or {}).items()))
    payload = json.loads(json.dumps(payload, default=_plain))  # as it will read back
    document = {
        "record": kind,
        "format": version,
        "checksum": _digest(kind, version, payload, files),
        "payload": payload,
        "files": files,
    }
    return json.dumps(document, indent=indent)


def decode_record(text: str | bytes, kind: str, version: int) -> Record:
    """The record in ``text`` if it is an intact ``kind`` record of format ``version``, else
    :class:`DamagedRecord`."""
    try:
        document = json.loads(text)
    except ValueError as error:  # UnicodeDecodeError and JSONDecodeError alike
        raise DamagedRecord(f"is not JSON ({error})") from None
    if not isinstance(document, dict) or not all(name in document for name in FIELDS):
        raise DamagedRecord(f"is not a record (it needs the fields {', '.join(FIELDS)})")
    if document["record"] != kind:
        raise DamagedRecord(f"is a {document['record']!r} record, not a {kind!r} record")
    if document["format"] != version:
        raise DamagedRecord(
            f"written in format {document['format']!r} by another hgvmodel version; this one "
            f"reads format {version}"
        )
    payload, files = document["payload"], document["files"]
    if not isinstance(payload, dict) or not isinstance(files, dict):
        raise DamagedRecord("has a payload or files that are not objects")
    if _digest(kind, version, payload, files) != document["checksum"]:
        raise DamagedRecord("does not match its checksum")
    return Record(kind, version, payload, {str(k): str(v) for k, v in files.items()})


def write_record(
    path: Path,
    kind: str,
    version: int,
    payload: dict,
    files: dict[str, str] | None = None,
    *,
    indent: int | None = None,
) -> Path:
    """Write a record at ``path`` atomically (after the files it vouches for)."""
    return atomic_write_text(path, encode_record(kind, version, payload, files, indent=indent))


def read_record(path: Path, kind: str, version: int) -> Record | None:
    """The record at ``path`` (see :func:`decode_record`); ``None`` if there is none.
    An unreadable file is a :class:`DamagedRecord`."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as error:
        raise DamagedRecord(f"is unreadable ({error.strerror or error})") from None
    return decode_record(data, kind, version)


def vouched_bytes(folder: Path, name: str, record: Record) -> bytes:
    """The bytes of file ``name`` (relative to ``folder``) that ``record`` vouches for,
    checked against the SHA-256 it records; :class:`DamagedRecord` if it is missing,
    unreadable or different."""
    digest = record.files.get(name)
    if digest is None:
        raise DamagedRecord(f"does not vouch for {name}")
    try:
        data = (Path(folder) / name).read_bytes()
    except OSError as error:
        raise DamagedRecord(f"vouches for {name}, which is unreadable ({error.strerror})") from None
    if checksum(data) != digest:
        raise DamagedRecord(f"vouches for {name}, which does not match its checksum")
    return data
