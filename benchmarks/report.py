"""The benchmark's report: figures beside their targets, detail tables, notes, as markdown.

Each figure is printed as it is added, so that a long run shows its progress.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class Figure:
    item: str
    name: str
    measured: str
    target: str = "—"
    verdict: str = "info"  # PASS | MISS | info | ERROR | skipped


@dataclass
class Report:
    figures: list[Figure] = field(default_factory=list)
    details: list[tuple[str, list[str], list[list[str]]]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def add(self, item, name, measured, target="—", verdict="info"):
        self.figures.append(Figure(item, name, measured, target, verdict))
        suffix = f" (target {target})" if target != "—" else ""
        print(f"  [{verdict}] {name}: {measured}{suffix}", flush=True)

    def check(
        self, item, name, value, limit, fmt, unit="", target_text=None, higher_is_better=False
    ):
        """A figure with a numeric target: PASS if ``value <= limit`` (``>=`` if higher is
        better)."""
        ok = value >= limit if higher_is_better else value <= limit
        if not math.isfinite(value):
            ok = False
        self.add(
            item,
            name,
            f"{value:{fmt}}{unit}",
            target_text or f"{'≥' if higher_is_better else '≤'} {limit:{fmt}}{unit}",
            "PASS" if ok else "MISS",
        )

    def ratios(self, item, label, ours, theirs, limit, detail=""):
        """Our wall time over the peer's, checked against ``limit``, then the CPU-time ratio."""
        self.check(
            item,
            f"{label} ratio ours / peer{detail}",
            ours["total_s"] / theirs["total_s"],
            limit,
            ".2f",
            "×",
        )
        self.add(
            item, f"{label} CPU-time ratio ours / peer", f"{ours['cpu_s'] / theirs['cpu_s']:.2f}×"
        )

    def side_by_side(self, item, label, ours, theirs, limit, target_note=""):
        """Our wall time over the peer's in each interleaved round (lists of samples, same
        order): the median ratio against ``limit``, with the range, the median CPU-time
        ratio and the load average now."""
        import os

        from timing import median, round_ratios

        walls, cpus = round_ratios(ours, theirs), round_ratios(ours, theirs, "cpu_s")
        self.check(
            item,
            f"{label} ratio ours / peer, median of {len(walls)} interleaved rounds "
            f"(range {min(walls):.2f}–{max(walls):.2f}; CPU-time ratio {median(cpus):.2f}×; "
            f"load average {os.getloadavg()[0]:.1f})",
            median(walls),
            limit,
            ".2f",
            "×",
            target_text=f"≤ {limit:.2f}×{target_note}",
        )
        return median(walls)

    def detail(self, title, header, rows):
        self.details.append((title, header, [[str(cell) for cell in row] for row in rows]))

    @property
    def failed(self) -> bool:
        """Whether a measurement failed to run (a MISS is not a failure)."""
        return any(f.verdict == "ERROR" for f in self.figures)

    def markdown(self, preamble: list[str]) -> str:
        lines = list(preamble)
        lines += ["", "| # | figure | measured | target | result |", "|---|---|---|---|---|"]
        for f in self.figures:
            lines.append(f"| {f.item} | {f.name} | {f.measured} | {f.target} | {f.verdict} |")
        for title, header, rows in self.details:
            lines += [
                "",
                f"### {title}",
                "",
                "| " + " | ".join(header) + " |",
                "|" + "---|" * len(header),
            ]
            lines += ["| " + " | ".join(row) + " |" for row in rows]
        if self.notes:
            lines += ["", "### Notes", ""] + [f"- {note}" for note in self.notes]
        return "\n".join(lines) + "\n"


def seconds(sample: dict, keys: tuple[str, ...], fmt: str = ".3f") -> list[str]:
    """The values of ``keys`` in ``sample``, formatted (table cells)."""
    return [f"{sample[key]:{fmt}}" for key in keys]


#: The phases of an in-process hgvmodel solve, as ``solves.solve_shuttle`` times them.
PHASES = ("build_s", "setup_s", "evaluation_s", "linear_algebra_s")
