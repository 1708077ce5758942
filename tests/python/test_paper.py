"""`linkdyn.paper` writes the study as `linkdyn paper` does."""

import json

import linkdyn


def test_the_quick_study_writes_every_case_the_figures_and_the_report(tmp_path, cli):
    result = linkdyn.paper(tmp_path / "py", quick=True, jobs=2)
    cli("paper", "--quick", "--quiet", "--out", str(tmp_path / "cli"))
    ours = sorted(p.relative_to(tmp_path / "py") for p in (tmp_path / "py").rglob("*") if p.is_file())
    theirs = sorted(p.relative_to(tmp_path / "cli") for p in (tmp_path / "cli").rglob("*") if p.is_file())
    assert ours == theirs and len(result["files"]) == len(ours) - 0
    assert (tmp_path / "py" / "report.md").exists()
    assert len(result["cases"]) == 34 and result["threads"] == 2
    for case in result["cases"]:
        summary = json.loads((tmp_path / "cli" / "cases" / f"{case['id']}.json").read_text())
        current = summary["summary"]["current"]
        assert (case["current_min"], case["current_max"]) == (current["min"], current["max"])


def test_the_clearance_study_example_runs(tmp_path):
    import pathlib
    import subprocess
    import sys

    import pandas as pd

    script = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / "clearance_study.py"
    done = subprocess.run(
        [sys.executable, str(script), "--out", str(tmp_path), "--points", "3"],
        capture_output=True, text=True,
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "clearance_study.png").stat().st_size > 10_000
    table = pd.read_csv(tmp_path / "clearance_sweep.csv")
    assert len(table) == 6 and (table["status"] == "ok").all()
    # A wider clearance gives a larger peak with the clearance link (converged numbers).
    link = table[table["model"] == "clearance-link"].sort_values("joint.clearance")
    assert link["peak_abs_current"].is_monotonic_increasing
