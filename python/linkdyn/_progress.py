"""``progress=`` arguments: False (silent), True (a line on ``sys.stderr``) or a callable."""

import sys
from typing import Any, Callable, Optional, Union

Progress = Union[bool, Callable[..., Any], None]


class _Line:
    """A one-line progress report on stderr (a notebook shows it under the cell)."""

    def __init__(self, what: str) -> None:
        self.what = what
        self.shown = False

    def __call__(self, done: float, total: Optional[float] = None) -> None:
        if total is None:
            text = f"{100.0 * done:5.1f} % {self.what}"
        else:
            text = f"{done}/{total} {self.what}"
        sys.stderr.write("\rlinkdyn: " + text)
        sys.stderr.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()


def callback(progress: Progress, what: str) -> Optional[Callable[..., Any]]:
    """The callable to hand to the native call (None for no progress)."""
    if progress is None or progress is False:
        return None
    if progress is True:
        return _Line(what)
    if callable(progress):
        return progress
    raise TypeError(f"progress: expected a bool or a callable, not {type(progress).__name__}")


def close(report: Optional[Callable[..., Any]]) -> None:
    if isinstance(report, _Line):
        report.close()
