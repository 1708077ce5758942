"""Random Python inputs: nested lists and dicts (some containing themselves), numpy
scalars and arrays, odd types, as ``set=`` values and ``scenario=`` dicts, never crash
the interpreter and never raise anything but ScenarioError: each is a scenario or a
message naming where it is wrong."""

import random

import numpy as np
import pytest

import linkdyn
from linkdyn import ScenarioError

KEYS = [
    "drive.speed",
    "links.coupler.modes",
    "joint.model",
    "drive.voltage",
    "initial.modal.coupler",
    "mechanism.bodies",
    "links.coupler",
]

#: Cases per run of the suite (each resolves a scenario: a fraction of a millisecond).
CASES = 2000


def leaf(rng):
    return rng.choice(
        [
            lambda: rng.uniform(-1e3, 1e3),
            lambda: rng.randint(-5, 5),
            lambda: rng.choice(["ideal", "contact", "", "x" * 50, "\x1b[31m"]),
            lambda: rng.choice([True, False]),
            lambda: np.float64(rng.uniform(0.1, 10.0)),
            lambda: np.int32(rng.randint(0, 4)),
            lambda: np.array([rng.uniform(0, 1) for _ in range(rng.randint(0, 3))]),
            lambda: np.zeros((2, 2)),
            lambda: float("nan"),
            lambda: 2**70,
            lambda: None,
            lambda: object(),
            lambda: b"bytes",
            lambda: 1 + 2j,
        ]
    )()


def value(rng, depth=0):
    kind = rng.random()
    if depth > 4 or kind < 0.5:
        return leaf(rng)
    if kind < 0.75:
        return [value(rng, depth + 1) for _ in range(rng.randint(0, 3))]
    return {rng.choice(["a", "modes", "speed", "coordinates", "rates", 3]): value(rng, depth + 1)
            for _ in range(rng.randint(0, 3))}


def looped(rng):
    """A list or dict that contains itself, somewhere down."""
    outer = [value(rng)] if rng.random() < 0.5 else {"a": value(rng)}
    inner = outer
    for _ in range(rng.randint(0, 3)):
        nxt = [inner] if rng.random() < 0.5 else {"b": inner}
        inner = nxt
    if isinstance(outer, list):
        outer.append(inner)
    else:
        outer["self"] = inner
    return inner


@pytest.mark.parametrize("seed", range(4))
def test_random_python_values_are_scenarios_or_scenario_errors(seed):
    rng = random.Random(seed)
    outcomes = {"resolved": 0, "refused": 0}
    for _ in range(CASES // 4):
        key = rng.choice(KEYS)
        v = looped(rng) if rng.random() < 0.1 else value(rng)
        as_set = rng.random() < 0.7
        try:
            if as_set:
                linkdyn.scenario(set={key: v})
            else:
                linkdyn.scenario({"drive": {"speed": v}} if rng.random() < 0.5 else {key: v})
            outcomes["resolved"] += 1
        except ScenarioError as e:
            message = str(e)
            assert message and len(message) < 5000 and "\x1b" not in message, message
            outcomes["refused"] += 1
    assert outcomes["refused"] > 0
    print(outcomes)
