"""Scenario arguments as the command line's inputs: TOML text, its origin, overrides."""

import os
from typing import Any, List, Mapping, Optional, Tuple, Union

from . import _native

#: What ``scenario=`` accepts: a path, TOML text, a dict of keys, or None (the baseline).
ScenarioLike = Union[None, str, "os.PathLike[str]", Mapping[str, Any]]

Source = Tuple[str, str, List[str]]


def _kind(scenario: ScenarioLike) -> str:
    if scenario is None:
        return "none"
    if isinstance(scenario, os.PathLike):
        return "file"
    if isinstance(scenario, Mapping):
        return "dict"
    if isinstance(scenario, str):
        # A path that exists is a path, whatever its name holds (`case=1.toml`,
        # `runs[3].toml`). Otherwise TOML text has a `=` or a `[table]`; a file name has
        # neither (nor a newline). An empty text is the baseline, as an empty file is.
        if "\n" not in scenario and scenario.strip() and os.path.isfile(scenario):
            return "file"
        looks_like_toml = (
            not scenario.strip() or "\n" in scenario or "=" in scenario or "[" in scenario
        )
        return "text" if looks_like_toml else "file"
    raise TypeError(
        "scenario: expected a path, TOML text, a dict of keys or None, not "
        f"{type(scenario).__name__}"
    )


def source(scenario: ScenarioLike, set: Optional[Mapping[str, Any]]) -> Source:
    """``(text, origin, overrides)`` for the native loader."""
    if set is not None and not isinstance(set, Mapping):
        raise TypeError(f"set: expected a dict of key paths, not {type(set).__name__}")
    value = dict(scenario) if isinstance(scenario, Mapping) else scenario
    overrides = dict(set) if set is not None else None
    return _native.source(_kind(scenario), value, overrides)
