"""Shared fixtures: the `linkdyn` command the Python package is checked against."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _cli_path() -> pathlib.Path:
    given = os.environ.get("LINKDYN_BIN")
    if given:
        return pathlib.Path(given)
    for profile in ("release", "debug"):
        path = ROOT / "target" / profile / "linkdyn"
        if path.exists():
            return path
    subprocess.run(["cargo", "build", "-p", "linkdyn-cli"], cwd=ROOT, check=True)
    return ROOT / "target" / "debug" / "linkdyn"


class Cli:
    """The `linkdyn` command line (LINKDYN_BIN, or the workspace's build)."""

    def __init__(self, path: pathlib.Path) -> None:
        self.path = path

    def __call__(self, *args: str, check: bool = True) -> subprocess.CompletedProcess:
        done = subprocess.run(
            [str(self.path), *args], capture_output=True, text=True, cwd=ROOT
        )
        if check and done.returncode != 0:
            raise AssertionError(f"linkdyn {' '.join(args)} failed:\n{done.stderr}")
        return done

    def error(self, *args: str) -> str:
        """The message of a failing command (stderr's `error: …`, without the prefix)."""
        done = self(*args, check=False)
        assert done.returncode != 0, f"linkdyn {' '.join(args)} succeeded"
        line = done.stderr.strip()
        assert line.startswith("error: "), line
        return line[len("error: "):]

    def run(self, out: pathlib.Path, *sets: str):
        """`linkdyn run --set …` into `out`: (timeseries columns, summary.json)."""
        args = ["run", "--quiet", "--out", str(out)]
        for s in sets:
            args += ["--set", s]
        self(*args)
        return read_csv(out / "timeseries.csv"), json.loads((out / "summary.json").read_text())


def read_csv(path: pathlib.Path):
    """A CSV of linkdyn as name → list of floats (its numbers parse back exactly)."""
    lines = path.read_text().splitlines()
    names = lines[0].split(",")
    columns = {n: [] for n in names}
    for line in lines[1:]:
        for n, v in zip(names, line.split(",")):
            columns[n].append(float(v))
    return columns


@pytest.fixture(scope="session")
def cli() -> Cli:
    return Cli(_cli_path())
