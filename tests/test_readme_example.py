"""The README: at most 200 lines, opening with the two set-up commands, and its first problem,
run as written, prints what the README says it prints."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _section(title: str) -> str:
    text = README.read_text()
    start = text.index(f"## {title}\n")
    end = text.find("\n## ", start + 1)
    return text[start : end if end > 0 else None]


def test_the_readme_is_a_front_door_that_opens_with_the_two_commands():
    lines = README.read_text().splitlines()
    assert len(lines) <= 200
    assert lines[:5] == [
        "# hgvmodel",
        "",
        "```bash",
        lines[3],
        lines[4],
    ]
    assert lines[3].startswith("./dev.sh study ") and lines[4].startswith("./dev.sh test ")
    assert lines[5] == "```"


@pytest.mark.solver
@pytest.mark.slow
def test_the_readme_first_problem_prints_what_the_readme_shows(capsys):
    section = _section("A first problem")
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    shown = re.search(r"prints[^\n]*:\n\n```\n(.*?)```", section, re.S).group(1).splitlines()
    namespace: dict = {}
    exec(compile(code, str(README), "exec"), namespace)
    printed = capsys.readouterr().out.strip().splitlines()
    assert namespace["result"].converged and namespace["result"].verified is True
    assert len(printed) == len(shown)
    # the solve's line: the same status, iterations, objective and verification error (its
    # wall time varies)
    wall_time = re.compile(r"[0-9.]+ s, ")
    assert wall_time.sub("", printed[0]) == wall_time.sub("", shown[0])
    assert printed[1:] == shown[1:]  # the final state and the table, to the printed digit
