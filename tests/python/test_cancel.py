"""Runs release the GIL, report progress, and stop on Ctrl-C or a raising callback."""

import os
import signal
import threading
import time

import pytest

import linkdyn

# About 10 s of simulation (contact with flexible links, 100 revolutions): far longer
# than any of the waits below.
LONG = {"joint.model": "contact", "simulation.cycles": 100}


def test_ctrl_c_stops_a_run_with_keyboard_interrupt():
    assert threading.current_thread() is threading.main_thread()
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        linkdyn.run(set=LONG)
    elapsed = time.perf_counter() - start
    timer.cancel()
    # The waiting thread polls every 50 ms and the integrator checks at every step.
    assert 0.5 <= elapsed < 1.5, elapsed


def test_ctrl_c_stops_a_sweep():
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        linkdyn.sweep(vary={"joint.clearance": [1e-4, 2e-4, 3e-4, 4e-4]}, set=LONG, jobs=2)
    timer.cancel()
    assert time.perf_counter() - start < 1.5


def test_an_exception_in_the_progress_callback_stops_the_run():
    seen = []

    def progress(fraction):
        seen.append(fraction)
        if fraction > 0.01:
            raise RuntimeError("enough")

    start = time.perf_counter()
    with pytest.raises(RuntimeError, match="enough"):
        linkdyn.run(set=LONG, progress=progress)
    assert time.perf_counter() - start < 5.0
    assert seen and seen[-1] > 0.01 and seen == sorted(seen)


def test_progress_rises_to_one():
    seen = []
    linkdyn.run(set={"joint.model": "contact", "simulation.cycles": 2}, progress=seen.append)
    assert seen and seen == sorted(seen) and seen[-1] == 1.0 and all(0 <= f <= 1 for f in seen)


def test_progress_true_writes_a_line_on_stderr(capsys):
    linkdyn.run(set={"joint.model": "contact", "simulation.cycles": 2}, progress=True)
    err = capsys.readouterr().err
    assert "linkdyn: 100.0 % simulated" in err and err.endswith("\n")


def test_the_gil_is_released_while_simulating():
    """A Python thread keeps running while a run simulates."""
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.perf_counter()
    run = linkdyn.run(set={"joint.model": "contact", "simulation.cycles": 2})
    end = time.perf_counter()
    stop.set()
    counter.join()
    during = [t for t in ticks if start <= t <= end]
    wall = end - start
    assert run.summary["wall_time_s"] > 0.1, "the run is too short to tell"
    # With the GIL held the thread would tick only in the 5 ms switch intervals between
    # Python bytecodes of the caller, i.e. not at all during the native call.
    assert len(during) > 0.3 * wall / 0.001, (len(during), wall)


def test_ctrl_c_stops_a_fit():
    import numpy as np

    t = np.arange(0.0, 5.0, 1e-3)
    record = {"t": t, "current": 10 * np.sin(2 * np.pi * t)}
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        # Flexible links with the contact joint: each of the fit's runs takes seconds.
        linkdyn.fit(record, set={"joint.model": "contact"},
                    estimate={"joint.clearance": (1e-4, 1e-3)}, jobs=2)
    timer.cancel()
    assert time.perf_counter() - start < 2.0
