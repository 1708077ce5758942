"""`linkdyn.sweep` against `linkdyn sweep`, locally and on a Dask cluster."""

import concurrent.futures

import numpy as np
import pandas as pd
import pytest

import linkdyn

VARY = {"joint.clearance": [1e-4, 2e-4, 5e-4], "drive.speed": [6.28, 18.85]}
# Short contact runs: every row has impacts, contact statistics and solver counts.
SET = {"joint.model": "contact", "simulation.cycles": 0.5}


def cli_table(cli, out, vary_args, sets, extra=()):
    args = ["sweep", "--quiet", "--out", str(out), *extra]
    for v in vary_args:
        args += ["--vary", v]
    for s in sets:
        args += ["--set", s]
    cli(*args)
    return pd.read_parquet(out / "sweep.parquet")


def assert_same_table(ours, theirs):
    """Same columns in the same order, same rows; numbers bit for bit, but the wall
    times (the one thing two runs of the same scenario do not share)."""
    assert list(ours.columns) == list(theirs.columns)
    assert len(ours) == len(theirs)
    for name in theirs.columns:
        a, b = ours[name], theirs[name]
        if "wall_time" in name:
            continue
        if pd.api.types.is_float_dtype(b):
            x, y = a.to_numpy(np.float64), b.to_numpy(np.float64)
            assert np.array_equal(x.view(np.uint64), y.view(np.uint64)), name
        else:
            assert [None if pd.isna(v) else v for v in a] == [
                None if pd.isna(v) else v for v in b
            ], name


SETS = ['joint.model="contact"', "simulation.cycles=0.5"]
VARY_ARGS = ["joint.clearance=[1e-4, 2e-4, 5e-4]", "drive.speed=[6.28, 18.85]"]


@pytest.fixture(scope="module")
def reference(cli, tmp_path_factory):
    return cli_table(cli, tmp_path_factory.mktemp("sweep"), VARY_ARGS, SETS)


def test_local_sweep_equals_the_cli(reference):
    table = linkdyn.sweep(vary=VARY, set=SET, jobs=2)
    assert len(table) == 6 and (table["status"] == "ok").all()
    assert table["contact.max_contact_force"].min() > 0
    assert_same_table(table, reference)


def test_a_sample_and_a_range_equal_the_cli(cli, tmp_path):
    theirs = cli_table(
        cli,
        tmp_path,
        ["joint.clearance=1e-4:5e-4:3log", "drive.speed=5:20:4"],
        ["simulation.cycles=0.25"],
        extra=["--sample", "lhs:5", "--seed", "7"],
    )
    ours = linkdyn.sweep(
        vary={"joint.clearance": "1e-4:5e-4:3log", "drive.speed": "5:20:4"},
        set={"simulation.cycles": 0.25},
        sample="lhs:5",
        seed=7,
    )
    assert_same_table(ours, theirs)


def test_a_failed_run_is_a_row_with_its_error(cli, tmp_path):
    vary = {"joint.clearance": [1e-4, -1.0]}
    ours = linkdyn.sweep(vary=vary, set={"simulation.cycles": 0.1})
    assert list(ours["status"]) == ["ok", "error"]
    assert "joint.clearance = -1" in ours["error"][1] and "must be > 0" in ours["error"][1]
    theirs = cli_table(cli, tmp_path, ["joint.clearance=[1e-4, -1.0]"], ["simulation.cycles=0.1"])
    assert_same_table(ours, theirs)


def test_a_process_pool_executor_gives_the_same_table(reference):
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        table = linkdyn.sweep(vary=VARY, set=SET, client=pool, batch_size=2)
    assert_same_table(table, reference)


def test_a_dask_cluster_of_two_worker_processes_gives_the_same_table(reference):
    import distributed  # installed by .ci/run: a missing Dask fails, never skips
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        table = linkdyn.sweep(vary=VARY, set=SET, client=client)
        # The runs really ran on the workers: each worker process has imported linkdyn.
        loaded = client.run(lambda: "linkdyn._native" in __import__("sys").modules)
    assert len(loaded) == 2 and all(loaded.values())
    assert_same_table(table, reference)


def test_progress_counts_the_runs():
    seen = []
    linkdyn.sweep(vary={"joint.clearance": [1e-4, 2e-4]}, set={"simulation.cycles": 0.5},
                  progress=lambda done, total: seen.append((done, total)))
    assert seen and seen[-1] == (2, 2)
    assert all(t == 2 and 0 <= d <= 2 for d, t in seen)
