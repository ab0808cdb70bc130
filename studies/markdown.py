"""Markdown output of the studies' reports (the thesis', the mission's): numbers in text,
table cells and GitHub-flavoured tables."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import pandas as pd


def format_value(value, spec: str | None = None) -> str:
    """One table cell: NaN/None -> "–", bool -> yes/no, numbers by ``spec`` (default 6 sig.)."""
    if value is None:
        return "–"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)) and spec is None:
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if math.isnan(value):
            return "–"
        if math.isinf(value):
            return "∞" if value > 0 else "−∞"
        return format(float(value), spec or ".6g")
    if isinstance(value, (int, np.integer)):
        return format(int(value), spec)
    return str(value)


def lines(*parts: str) -> str:
    """``parts`` one per line (a part may span several; ``""`` is a blank line)."""
    return "\n".join(parts)


def counts(values) -> str:
    """``"27× optimal, 1× propagated"``: how often each value occurs, most frequent first."""
    return ", ".join(f"{n}× {s}" for s, n in values.value_counts().items())


def fmt(value, spec: str = ".4g") -> str:
    """A number for the text: like :func:`format_value` (NaN -> "–"), default 4 significant."""
    return format_value(value, spec)


def e_notation(value: float, digits: int = 5) -> str:
    """``value`` as the thesis prints it, mantissa and power of ten: 16947 -> ``1.6947e4``,
    1e-4 -> ``1e-4`` (``digits`` significant digits at most)."""
    exponent = math.floor(math.log10(abs(value)))
    return f"{value / 10.0**exponent:.{digits}g}e{exponent}"


def markdown_table(
    frame: pd.DataFrame,
    formats: Mapping[str, str] | None = None,
    headers: Mapping[str, str] | None = None,
) -> str:
    """A GitHub-flavoured markdown table of ``frame`` (no index); numbers right-aligned.

    ``formats`` maps column -> format spec (e.g. ``".1f"``); ``headers`` renames columns.
    ``|`` in cells is escaped and newlines become spaces. The text ends with a newline.
    """
    import pandas as pd

    formats, headers = dict(formats or {}), dict(headers or {})

    def cell(text: str) -> str:
        return str(text).replace("|", "\\|").replace("\n", " ")

    columns = list(frame.columns)
    head = "| " + " | ".join(cell(headers.get(c, c)) for c in columns) + " |"
    numeric = [
        pd.api.types.is_numeric_dtype(frame[c]) and not pd.api.types.is_bool_dtype(frame[c])
        for c in columns
    ]
    rule = "|" + "|".join("---:" if n else "---" for n in numeric) + "|"
    body = [
        "| "
        + " | ".join(
            cell(format_value(v, formats.get(c))) for c, v in zip(columns, row, strict=True)
        )
        + " |"
        for row in frame.itertuples(index=False, name=None)
    ]
    return "\n".join([head, rule, *body]) + "\n"
