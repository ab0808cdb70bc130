"""Where a study's or a sweep's tasks run (:mod:`.executor`: the interface, serial and Dask)
and how a run gets its executor (:mod:`.cluster`: serial, a local Dask cluster, or a
scheduler by address). Only :mod:`.cluster` and the Dask executor touch ``distributed``, and
only inside functions."""

from hgvmodel.execution.cluster import executor_for, usable_cpus
from hgvmodel.execution.executor import (
    Completion,
    DaskExecutor,
    Executor,
    Handle,
    Progress,
    SerialExecutor,
    TaskCancelled,
    active,
    current,
    publish,
    say,
    stop_requested,
    using,
)

__all__ = [
    "Completion",
    "DaskExecutor",
    "Executor",
    "Handle",
    "Progress",
    "SerialExecutor",
    "TaskCancelled",
    "active",
    "current",
    "executor_for",
    "publish",
    "say",
    "stop_requested",
    "usable_cpus",
    "using",
]
