"""How a local cluster's workers start (hgvmodel.execution.cluster): the forkserver they are
forked from can be started ahead of the cluster, leaving the caller's environment as it was;
a cluster started afterwards forks its workers from it, and they get the threading settings
the cluster's nannies give workers otherwise, and one hash secret; ``HGV_WORKER_PRELOAD=0``
starts none."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

from hgvmodel.execution.cluster import WORKER_ENVIRONMENT, preload_enabled

# Runs in a fresh interpreter (multiprocessing keeps one forkserver per process): "ahead"
# starts the forkserver first, "nanny" leaves it to the cluster; "cluster" then starts a
# local cluster. Prints what it found, as JSON.
SCRIPT = textwrap.dedent(
    """
    import json, os, sys
    from hgvmodel.execution.cluster import dask_client, start_worker_forkserver

    NAMES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")

    def children(pid):
        found = []
        for name in os.listdir("/proc"):
            try:
                with open(f"/proc/{name}/stat") as file:
                    fields = file.read().rsplit(")", 1)[1].split()
                with open(f"/proc/{name}/cmdline", "rb") as file:
                    command = file.read()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append((int(name), b"forkserver" in command))
        return found

    def worker():
        return os.getppid(), {name: os.environ.get(name) for name in NAMES}, hash("hgv")

    mode = sys.argv[1]
    before = dict(os.environ)
    report = {}
    if mode == "ahead":
        report["started"] = start_worker_forkserver(("json",))
        report["unchanged"] = dict(os.environ) == before
    report["servers"] = [pid for pid, server in children(os.getpid()) if server]
    if "cluster" in sys.argv[2:]:
        with dask_client(None, 2, preload=("json",)) as client:
            found = list(client.run(worker).values())
        servers = [pid for pid, server in children(os.getpid()) if server]
        report["forked_from_the_forkserver"] = {found[0] for found in found} == set(servers)
        report["workers"] = [environment for _, environment, _ in found]
        report["hashes"] = len({hashed for _, _, hashed in found})
    print(json.dumps(report))
    """
)


def _run(*arguments: str, **environment: str) -> dict:
    env = {**os.environ, **environment}
    for name in WORKER_ENVIRONMENT:
        env.pop(name, None)  # the caller's own settings would hide what the start adds
    done = subprocess.run(
        [sys.executable, "-c", SCRIPT, *arguments],
        env=env,
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.splitlines()[-1])


@pytest.mark.skipif(not preload_enabled()[0], reason=preload_enabled()[1])
def test_workers_forked_from_a_forkserver_started_ahead_get_the_nannies_environment():
    ahead, nanny = _run("ahead", "cluster"), _run("nanny", "cluster")
    assert ahead["started"] and len(ahead["servers"]) == 1
    assert ahead["unchanged"]  # this process's environment is as it was
    assert nanny["servers"] == []  # nothing started before the cluster
    assert ahead["forked_from_the_forkserver"] and nanny["forked_from_the_forkserver"]
    assert ahead["workers"] == nanny["workers"] == [WORKER_ENVIRONMENT] * 2
    # and one hash secret, as distributed's PYTHONHASHSEED gives its workers: inherited
    assert ahead["hashes"] == nanny["hashes"] == 1


def test_no_forkserver_starts_ahead_without_the_preload():
    report = _run("ahead", HGV_WORKER_PRELOAD="0")
    assert report == {"started": False, "unchanged": True, "servers": []}
