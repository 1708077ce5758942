"""Every error path raises the right exception with the command line's message."""

import json
import pickle

import pytest

import linkdyn
from linkdyn import ScenarioError, SolverError


# (set= of the Python call, the same as `linkdyn run --set` arguments)
BAD_SETS = [
    ({"joint.clearence": 1e-4}, ["joint.clearence=0.0001"]),  # unknown key, close matches
    ({"joint.clearance": -1e-4}, ["joint.clearance=-0.0001"]),  # a rule of the model
    ({"links.rocker.mass": "heavy"}, ['links.rocker.mass="heavy"']),  # wrong type
    ({"mechanism.assembly": "sideways"}, ['mechanism.assembly="sideways"']),  # unknown word
    ({"drive.voltage": [[0, 24], [1]]}, ["drive.voltage=[[0, 24], [1]]"]),  # bad table
    ({"links.coupler.length": 5.0}, ["links.coupler.length=5.0"]),  # loop cannot close
]


@pytest.mark.parametrize("python_set, cli_sets", BAD_SETS)
def test_invalid_scenarios_raise_scenario_error_with_the_cli_message(python_set, cli_sets, cli):
    args = ["run", "--quiet", "--out", "/tmp/linkdyn-never-written"]
    for s in cli_sets:
        args += ["--set", s]
    expected = cli.error(*args)
    with pytest.raises(ScenarioError) as caught:
        linkdyn.run(set=python_set)
    assert str(caught.value) == expected
    assert isinstance(caught.value, ValueError)
    # The check without a run raises the same.
    with pytest.raises(ScenarioError, match="^" + __import__("re").escape(expected) + "$"):
        linkdyn.scenario(set=python_set)


def test_scenario_text_and_file_errors_name_the_origin(tmp_path, cli):
    path = tmp_path / "bad.toml"
    path.write_text("[motor]\nresistence = 1.0\n")
    expected = cli.error("run", str(path), "--out", str(tmp_path / "out"))
    with pytest.raises(ScenarioError) as caught:
        linkdyn.run(path)
    assert str(caught.value) == expected and "`motor.resistance`" in expected
    with pytest.raises(ScenarioError, match=r"unknown key `motor.resistence` \(in scenario text\)"):
        linkdyn.run("[motor]\nresistence = 1.0\n")
    with pytest.raises(ScenarioError, match=r"in scenario dict"):
        linkdyn.run({"motor": {"resistence": 1.0}})
    with pytest.raises(ScenarioError, match=r"scenario text: invalid TOML"):
        linkdyn.run("[motor\nresistance = 1.0")
    missing = tmp_path / "missing.toml"
    with pytest.raises(ScenarioError, match="missing.toml: No such file"):
        linkdyn.run(missing)


def test_python_values_that_are_no_scenario_value_are_named():
    with pytest.raises(ScenarioError, match=r"^drive.speed: a value of type object cannot be"):
        linkdyn.run(set={"drive.speed": object()})
    with pytest.raises(ScenarioError, match=r"does not fit 64 bits"):
        linkdyn.run(set={"links.coupler.modes": 2**70})
    with pytest.raises(TypeError, match="scenario: expected a path"):
        linkdyn.run(42)
    with pytest.raises(TypeError, match="set: expected a dict"):
        linkdyn.run(set=[("drive.speed", 1.0)])
    with pytest.raises(TypeError, match="progress: expected a bool or a callable"):
        linkdyn.run(set={"simulation.cycles": 0.01}, progress="yes")


def failing_run(cli, sets):
    """The CLI's message and the Python exception of the same failing run."""
    args = ["run", "--quiet", "--out", "/tmp/linkdyn-never-written"]
    for key, value in sets.items():
        args += ["--set", f"{key}={json.dumps(value)}"]  # JSON numbers and strings are TOML
    expected = cli.error(*args)
    with pytest.raises(SolverError) as caught:
        linkdyn.run(set=sets)
    return expected, caught.value


def test_a_solver_failure_raises_solver_error_with_time_and_cause(cli):
    expected, e = failing_run(cli, {"joint.model": "contact", "simulation.max_steps": 100})
    assert str(e) == expected and isinstance(e, RuntimeError)
    assert e.kind == "step-limit"
    # 100 steps of at most 1.06e-4 s (the five-stage bound of the rocker's resolved
    # 2247 Hz mode over one revolution) end before 0.0106 s.
    assert 0.0 < e.time < 0.011 and f"t = {e.time:.4g}" in str(e)
    assert "simulation.max_steps = 100 steps used up" in e.cause
    back = pickle.loads(pickle.dumps(e))
    assert (str(back), back.time, back.cause, back.kind) == (str(e), e.time, e.cause, e.kind)


def test_a_failure_names_the_values_of_extreme_scale(cli):
    expected, e = failing_run(cli, {"drive.mode": "voltage", "drive.voltage": 1e300})
    assert str(e) == expected and "drive.voltage = 1e300" in expected
    assert e.time is not None and e.time < 1e-50


@pytest.mark.parametrize(
    "kwargs, cli_args",
    [
        ({"vary": {"joint.clearence": [1e-4]}}, ["--vary", "joint.clearence=[1e-4]"]),
        ({"vary": {"joint.clearance": "1:2"}}, ["--vary", "joint.clearance=1:2"]),
        ({"vary": {"joint.clearance": "1e-4:5e-4:3"}, "sample": "lhs:0"},
         ["--vary", "joint.clearance=1e-4:5e-4:3", "--sample", "lhs:0"]),
        ({"vary": {"joint.clearance": ["wide"]}}, ["--vary", 'joint.clearance=["wide"]']),
    ],
)
def test_sweep_errors_are_the_clis(kwargs, cli_args, cli, tmp_path):
    expected = cli.error("sweep", "--quiet", "--out", str(tmp_path), *cli_args)
    with pytest.raises(ScenarioError) as caught:
        linkdyn.sweep(**kwargs)
    assert str(caught.value) == expected


def test_sweep_arguments_are_checked():
    with pytest.raises(ScenarioError, match="vary: expected a dict"):
        linkdyn.sweep(vary={})
    with pytest.raises(ScenarioError, match="jobs: 0 threads"):
        linkdyn.sweep(vary={"joint.clearance": [1e-4]}, jobs=0)
    with pytest.raises(ScenarioError, match="batch_size: 0"):
        linkdyn.sweep(vary={"joint.clearance": [1e-4]}, client=object(), batch_size=0)


def test_values_that_contain_themselves_or_nest_too_deep_are_named():
    looped = {"coordinates": [0.0]}
    looped["self"] = looped
    with pytest.raises(ScenarioError, match=r"initial.modal.rod.self.self.*nested more than 32"):
        linkdyn.run(set={"initial.modal.rod": looped})
    listed = [1.0]
    listed.append(listed)
    with pytest.raises(ScenarioError, match=r"drive.speed\[1\]\[1\].*nested more than 32"):
        linkdyn.run(set={"drive.speed": listed})
    deep = 1.0
    for _ in range(30000):
        deep = [deep]
    with pytest.raises(ScenarioError, match="nested more than 32"):
        linkdyn.run(scenario={"drive": {"speed": deep}})


def test_whole_number_arguments_are_checked():
    with pytest.raises(ScenarioError, match=r"seed: -1; expected at least 0"):
        linkdyn.sweep(vary={"joint.clearance": [1e-4]}, seed=-1)
    with pytest.raises(ScenarioError, match=r"jobs: -1 threads; expected at least 1"):
        linkdyn.sweep(vary={"joint.clearance": [1e-4]}, jobs=-1)
    with pytest.raises(ScenarioError, match=r"jobs: 2.5 is not a whole number"):
        linkdyn.paper(jobs=2.5)
    # A billion-run range is counted and refused, not built (it took 32 GB).
    with pytest.raises(ScenarioError, match=r"1000000000 × drive.speed.*more than 10000000 runs"):
        linkdyn.sweep(vary={"drive.speed": "1:2:1000000000"})


def test_more_jobs_than_cores_or_runs_is_capped_with_a_warning():
    with pytest.warns(UserWarning, match=r"jobs=10000: 1 threads \(\d+ cores, 1 runs\)"):
        table = linkdyn.sweep(
            vary={"joint.clearance": [1e-4]},
            set={"simulation.cycles": 0.01, "links.coupler.modes": 0},
            jobs=10000,
        )
    assert list(table["status"]) == ["ok"]


def test_a_path_that_exists_is_a_path_whatever_its_name(tmp_path):
    for name in ["case=1.toml", "runs[3].toml"]:
        path = tmp_path / name
        path.write_text("[drive]\nspeed = 3.0\n[simulation]\ncycles = 0.01\n")
        run = linkdyn.run(str(path))
        assert run.scenario["drive"]["speed"] == 3.0
