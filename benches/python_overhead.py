"""What `linkdyn.run` costs over the Rust simulation it wraps (a benchmark, not a test).

For each case, runs `linkdyn.run` REPEAT times and compares its wall time (as Python
sees it) with the simulation's own wall time (`summary["wall_time_s"]`, measured inside
the Rust `simulate`). The difference is the binding's overhead: argument conversion,
scenario parsing and validation, the thread that watches for Ctrl-C, the summary's JSON,
and the numpy views. Prints medians.

    pip install .  &&  python benches/python_overhead.py [REPEAT]
"""

import statistics
import sys
import time

import linkdyn

RIGID = {"links.crank.modes": 0, "links.coupler.modes": 0, "links.rocker.modes": 0}
CASES = {
    "rigid, 2 revolutions (algebraic)": RIGID,
    "EI = 47.4e3, 2 revolutions (exponential)": {},
    "contact, EI = 2.37e3, 1 revolution (Radau)": {
        "joint.model": "contact",
        "links.coupler.flexural_rigidity": 2.37e3,
        "simulation.cycles": 1,
    },
    "rigid, 0.01 revolution (the fixed cost)": {**RIGID, "simulation.cycles": 0.01},
}


def main() -> None:
    repeat = int(sys.argv[1]) if len(sys.argv) > 1 else 30
    print(f"{'case':<46} {'linkdyn.run':>12} {'simulate':>10} {'overhead':>10} {'ratio':>7}")
    for name, sets in CASES.items():
        linkdyn.run(set=sets)  # warm up
        total, inner = [], []
        for _ in range(repeat):
            start = time.perf_counter()
            run = linkdyn.run(set=sets)
            total.append(time.perf_counter() - start)
            inner.append(run.summary["wall_time_s"])
        t, s = statistics.median(total), statistics.median(inner)
        o = statistics.median(a - b for a, b in zip(total, inner))
        print(f"{name:<46} {t * 1e3:9.3f} ms {s * 1e3:7.3f} ms {o * 1e3:7.3f} ms {t / s:7.3f}")


if __name__ == "__main__":
    main()
