"""The slider-crank with a worn rod–slider joint, against the ideal joint.

Runs `examples/slider-crank-clearance.toml` (the clearance benchmark of Flores and
Ambrósio: c = 0.5 mm at the rod–slider joint, 5000 rpm, no gravity) and the same
mechanism with ideal joints, and draws over the second revolution

- the slider acceleration against the crank angle (the impacts' spikes on the ideal
  curve);
- the journal's orbit in the bearing, ε/c (the unit circle is the bearing's wall);
- the contact force against the crank angle.

    pip install .            # at the repository root: the linkdyn package
    pip install matplotlib
    python examples/python/slider_crank_clearance.py [--out DIR]

Writes DIR/slider_crank_clearance.png (default out/python) and prints the ranges. About
1 s. docs/mechanisms.md describes the figure.
"""

import argparse
import os
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only: no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import linkdyn  # noqa: E402

EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "slider-crank-clearance.toml"


def second_revolution(run: linkdyn.Run) -> dict:
    ts = run.timeseries
    keep = ts["theta2"] >= ts["theta2"][0] + 2 * np.pi
    return {name: values[keep] for name, values in ts.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join("out", "python"))
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)

    worn = linkdyn.run(EXAMPLE)
    ideal = linkdyn.run(EXAMPLE, set={"joint.model": "ideal"})
    w, i = second_revolution(worn), second_revolution(ideal)
    c = worn.scenario["joint"]["clearance"]
    degrees = lambda ts: np.degrees(ts["theta2"] - 2 * np.pi)  # noqa: E731

    fig, (acc, orbit, force) = plt.subplots(1, 3, figsize=(15, 4.5))
    acc.plot(degrees(w), w["slider_acceleration"] / 1e3, lw=0.7, label="clearance c = 0.5 mm")
    acc.plot(degrees(i), i["slider_acceleration"] / 1e3, lw=1.5, color="k", label="ideal joints")
    acc.set(xlabel="crank angle θ2 (°)", ylabel="slider acceleration (km/s²)", xlim=(0, 360))
    acc.legend(loc="lower left")
    wall = np.linspace(0, 2 * np.pi, 200)
    orbit.plot(np.cos(wall), np.sin(wall), color="0.6", lw=1)
    orbit.plot(w["ex"] / c, w["ey"] / c, lw=0.6)
    orbit.set(xlabel="εx / c", ylabel="εy / c", aspect="equal", title="journal orbit (ε = bearing − journal)")
    force.plot(degrees(w), w["contact_force"] / 1e3, lw=0.7)
    force.set(xlabel="crank angle θ2 (°)", ylabel="contact force (kN)", xlim=(0, 360))
    fig.suptitle("slider-crank, rod–slider clearance (Flores–Ambrósio benchmark), second revolution")
    fig.tight_layout()
    path = os.path.join(args.out, "slider_crank_clearance.png")
    fig.savefig(path, dpi=110)

    for name, ts in (("ideal", i), ("clearance", w)):
        a = ts["slider_acceleration"]
        print(f"{name:10} slider acceleration {a.min():10.0f} … {a.max():9.0f} m/s²")
    contact = worn.summary["contact"]
    print(f"peak contact force {contact['max_contact_force']:.0f} N, "
          f"{contact['impacts_per_revolution']:.0f} impacts a revolution; wrote {path}")


if __name__ == "__main__":
    main()
