"""How the joint's clearance changes the motor current: a small sweep, in Python.

Runs the source paper's four-bar (flexible links, 1 rev/s) with a clearance at the
crank–coupler joint, and draws

- left: the current against time over one revolution for three clearances
  (journal-bearing contact: free flight, impacts, contact);
- right: the peak |current| against the clearance, for the contact model and for the
  paper's constant-contact clearance link (a sweep of each).

    pip install .            # at the repository root: the linkdyn package
    pip install matplotlib
    python examples/python/clearance_study.py [--out DIR] [--points N]

Writes DIR/clearance_study.png (default out/python) and DIR/clearance_sweep.csv, and
prints the table. About 10 s on two cores. The contact model's spikes are as large as
the impacts make them, not converged values (docs/contact-convergence.md); the
clearance link's peak is.
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

import linkdyn  # noqa: E402

CLEARANCES = [1e-4, 2e-4, 5e-4]  # m


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join("out", "python"))
    parser.add_argument("--points", type=int, default=8, help="clearances in each sweep")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    # The current against time: one run per clearance, one revolution.
    runs = {
        c: linkdyn.run(set={"joint.model": "contact", "joint.clearance": c, "simulation.cycles": 1})
        for c in CLEARANCES
    }

    # The peak |current| against the clearance: a sweep per joint model (in parallel on
    # every core; pass client=dask.distributed.Client(...) to use a cluster instead).
    tables = []
    for model in ("contact", "clearance-link"):
        table = linkdyn.sweep(
            vary={"joint.clearance": f"5e-5:5e-4:{args.points}log"},
            set={"joint.model": model},
        )
        table.insert(1, "model", model)
        tables.append(table)
    table = pd.concat(tables, ignore_index=True)
    table["peak_abs_current"] = table[["current.max", "current.min"]].abs().max(axis=1)

    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    for c, run in runs.items():
        ts = run.timeseries
        left.plot(ts["t"], ts["current"], lw=0.8, label=f"c = {c * 1e3:g} mm")
    rigid = runs[CLEARANCES[0]].timeseries
    left.plot(rigid["t"], rigid["current_rigid"], "k--", lw=0.8, label="rigid, ideal joint")
    left.set(xlabel="t (s)", ylabel="current i (A)", title="Contact model, one revolution")
    left.legend(fontsize=8)
    for model, rows in table.groupby("model", sort=False):
        ok = rows[rows["status"] == "ok"]
        right.plot(ok["joint.clearance"] * 1e3, ok["peak_abs_current"], "o-", label=model)
    right.set(xscale="log", xlabel="clearance c (mm)", ylabel="peak |i| (A)",
              title="Peak current against the clearance (2 revolutions)")
    right.set_xticks([0.05, 0.1, 0.2, 0.5], labels=["0.05", "0.1", "0.2", "0.5"])
    right.minorticks_off()
    right.legend(fontsize=8)
    figure = os.path.join(args.out, "clearance_study.png")
    fig.savefig(figure, dpi=120)

    csv = os.path.join(args.out, "clearance_sweep.csv")
    table.to_csv(csv, index=False)
    columns = ["model", "joint.clearance", "status", "peak_abs_current", "contact.impacts"]
    print(table[columns].to_string(index=False))
    print(f"wrote {figure} and {csv}")


if __name__ == "__main__":
    main()
