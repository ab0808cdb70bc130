"""What travels between a run's process and its Dask workers: a task's :class:`TaskOutput`
(its value or error, what it published, its warnings), a value many tasks take as one
:class:`Pickled` block, and how a task takes its arguments back from them
(:func:`argument_value`)."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class TaskOutput:
    """What a task run on a worker sends back: its value or error, what it published and the
    warnings it raised (message, category, file, line)."""

    value: object = None
    error: BaseException | None = None
    published: list = field(default_factory=list)
    warnings: list[tuple] = field(default_factory=list)


@dataclass(frozen=True)
class Pickled:
    """A value scattered as one block of bytes, unpickled by each task that takes it: Dask
    sends bytes as they are, and walks an object graph (``benchmarks/scatter.py``)."""

    data: bytes

    @classmethod
    def of(cls, value: object) -> Pickled:
        import cloudpickle

        return cls(cloudpickle.dumps(value))

    def load(self) -> object:
        import cloudpickle

        return cloudpickle.loads(self.data)


def argument_value(argument):
    """A task's argument as the task takes it: a :class:`Pickled` value unpickled, an
    earlier task's :class:`TaskOutput` as its value (its error raised again)."""
    if isinstance(argument, Pickled):
        argument = argument.load()
    if isinstance(argument, TaskOutput):
        if argument.error is not None:
            raise argument.error
        return argument.value
    return argument


def unique_warnings(caught: list) -> list:
    """Each warning once (message, category, place), as the default filter shows them."""
    seen, unique = set(), []
    for item in caught:
        signature = (str(item.message), item.category, item.filename, item.lineno)
        if signature not in seen:
            seen.add(signature)
            unique.append(item)
    return unique
