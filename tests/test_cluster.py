"""A study on a real Dask cluster on localhost: a scheduler and two single-threaded worker
processes started as a user would (``dask scheduler``, ``dask worker --nworkers 2 --nthreads
1``), ``hgv study thesis --scheduler`` run on it, one worker killed while the chains run: the
scheduler runs its tasks again elsewhere, and every table equals a run on the local cluster.
The processes the test started are stopped at the end."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

pytestmark = [pytest.mark.solver, pytest.mark.slow]

BIN = Path(sys.executable).parent
#: Columns that record how a run went, not what it computed.
PROVENANCE = ("wall_time_s", "resumed", "model")


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _start(command: list[str], log: Path) -> subprocess.Popen:
    handle = log.open("w")
    return subprocess.Popen(
        command, stdout=handle, stderr=subprocess.STDOUT, start_new_session=True
    )


def _stop(process: subprocess.Popen) -> None:
    """Stop ``process`` and everything in its session (a worker's nannies and workers)."""
    for number in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(process.pid, number)
        except ProcessLookupError:
            return
        try:
            process.wait(timeout=15)
            return
        except subprocess.TimeoutExpired:
            continue


@pytest.fixture
def cluster(tmp_path):
    """``(address, worker pids)`` of a scheduler with two worker processes on localhost."""
    from distributed import Client

    address = f"tcp://127.0.0.1:{_free_port()}"
    host, port = address.removeprefix("tcp://").split(":")
    scheduler = _start(
        [str(BIN / "dask"), "scheduler", "--host", host, "--port", port, "--no-dashboard"],
        tmp_path / "scheduler.log",
    )
    workers = _start(
        [str(BIN / "dask"), "worker", address, "--nworkers", "2", "--nthreads", "1",
         "--no-dashboard", "--local-directory", str(tmp_path / "workers")],
        tmp_path / "workers.log",
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 90
        while True:
            try:
                with Client(address, timeout=5) as client:
                    client.wait_for_workers(2, timeout=max(1.0, deadline - time.monotonic()))
                    pids = client.run(os.getpid)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        yield address, pids
    finally:
        _stop(workers)
        _stop(scheduler)
    assert workers.poll() is not None and scheduler.poll() is not None


def _tables(out: Path) -> dict[str, pd.DataFrame]:
    found = {}
    for path in sorted(out.rglob("*.csv")):
        frame = pd.read_csv(path)
        found[path.relative_to(out).as_posix()] = frame.drop(
            columns=[c for c in PROVENANCE if c in frame]
        )
    return found


def _watch(process: subprocess.Popen, lines: list[str], seen: threading.Event, text: str):
    for line in process.stdout:
        lines.append(line)
        if text in line:
            seen.set()


def test_the_thesis_on_a_real_cluster_survives_a_killed_worker(tmp_path, cluster):
    address, pids = cluster
    command = [str(BIN / "hgv"), "study", "thesis", "--no-figures", "--out"]
    remote = subprocess.Popen(
        [*command, str(tmp_path / "remote"), "--scheduler", address],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    lines: list[str] = []
    trunk_done = threading.Event()
    # the trunk's progress arrives with its task: after it the chains run on both workers
    reader = threading.Thread(target=_watch, args=(remote, lines, trunk_done, "step 3 ("))
    reader.start()
    assert trunk_done.wait(timeout=600), "".join(lines)
    time.sleep(1.0)
    victim = sorted(pids.values())[0]
    os.kill(victim, signal.SIGKILL)
    assert remote.wait(timeout=900) == 0, "".join(lines)
    reader.join()
    manifest = json.loads((tmp_path / "remote" / "manifest.json").read_text())
    executor = manifest["payload"]["executor"]
    assert executor["executor"] == "dask" and executor["scheduler"] == address
    local = subprocess.run(
        [*command, str(tmp_path / "local")], capture_output=True, text=True, timeout=900
    )
    assert local.returncode == 0, local.stdout + local.stderr
    remote_tables, local_tables = _tables(tmp_path / "remote"), _tables(tmp_path / "local")
    assert len(remote_tables) > 30 and sorted(remote_tables) == sorted(local_tables)
    for name, frame in remote_tables.items():
        pd.testing.assert_frame_equal(frame, local_tables[name], obj=name)
