"""The first module a local cluster's forkserver imports (:mod:`~hgvmodel.execution.cluster`):
it makes that process, and so every worker forked from it, ignore SIGTERM and SIGINT. A batch
system's SIGTERM (or ``kill -TERM -PGID``), or a Ctrl-C, reaches the whole process group; the
forkserver dying of it would look to ``distributed`` as if every worker it forked had exited,
and the run could not let its steps in flight finish. (multiprocessing makes the forkserver
ignore SIGINT too, but only once it has imported its preload list: a Ctrl-C while the stack is
being imported would end it with a traceback.) The forkserver still ends with the run (when
the run's end of its pipe closes), and so do its workers. Imported anywhere but in a
forkserver, it does nothing."""

import signal
import sys


def _in_a_forkserver() -> bool:
    return "multiprocessing.forkserver" in sys.modules and sys.argv[:1] == ["-c"]


if _in_a_forkserver():
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
