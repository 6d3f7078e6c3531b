"""The default executor: the points in this process, one after another, in order."""

from __future__ import annotations

from typing import Callable, Iterable, Iterator

__all__ = ["SerialExecutor"]


class SerialExecutor:
    """Runs each task in this process, in the order of the items (the default executor)."""

    def map(self, task: Callable, items: Iterable) -> Iterator:
        """task(item) for each item, yielded in the order of the items as each finishes.

        Parameters
        ----------
        task : callable
            The task, called on each item in this process.
        items : iterable
            What the task is called on.

        Yields
        ------
        object
            Each item's result.
        """
        for item in items:
            yield task(item)

    def close(self) -> None:
        """Nothing to release."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self) -> str:
        return "SerialExecutor()"
