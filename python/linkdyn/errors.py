"""The exceptions of linkdyn.

- :class:`ScenarioError` (a :class:`ValueError`): the scenario or an argument is invalid.
  Its message is the command line's: the key, the value and the rule it breaks.
- :class:`SolverError` (a :class:`RuntimeError`): a valid run failed. ``time`` is the
  simulated time of the failure (s), ``cause`` the reason, ``kind`` its class.
"""

from typing import Optional

__all__ = ["LinkdynError", "ScenarioError", "SolverError"]


class LinkdynError(Exception):
    """Base class of linkdyn's errors: catch it for any of ScenarioError and SolverError."""


class ScenarioError(LinkdynError, ValueError):
    """An invalid scenario, override or argument.

    The message names the key (or argument), the value and what was expected, as the
    command line's ``linkdyn run --set KEY=VALUE`` does, e.g.
    ``unknown key `joint.clearence` (in --set joint.clearence=0.0001); did you mean `joint.clearance`?``
    """


class SolverError(LinkdynError, RuntimeError):
    """A run that failed while simulating.

    Attributes:
        time: simulated time of the failure in s (``None`` when none applies).
        cause: the failure's own message, without the scenario's hints.
        kind: ``"integrator"``, ``"step-limit"``, ``"kinematics"``, ``"quasi-static"``
            or ``"non-finite"``.
    """

    def __init__(
        self,
        message: str,
        time: Optional[float] = None,
        cause: Optional[str] = None,
        kind: Optional[str] = None,
    ) -> None:
        super().__init__(message)
        self.time = time
        self.cause = cause if cause is not None else message
        self.kind = kind

    def __reduce__(self):
        # Pickle with every attribute (a sweep's errors may cross processes).
        return (type(self), (str(self), self.time, self.cause, self.kind))
