//! The study's figures, built from the case results as plain [`Figure`] data.

use crate::cases::{Case, Links, CLOSED_LOOP_CONTROLLER, SPEEDS, UNDEFORMED_START_DAMPING};
use crate::stats::mode_frequencies;
use crate::{CaseResult, Study};
use linkdyn::analysis::amplitude_spectrum;
use linkdyn::scenario::{DriveMode, InitialDeflection, JointKind};
use linkdyn_plot::{
    decade_range, padded_range, Axis, Figure, Legend, Marker, Panel, Series, BLACK_LINE, GREY_LINE,
};

/// Every figure of the study with its file stem.
pub fn all(study: &Study) -> Vec<(&'static str, Figure)> {
    vec![
        ("fig6_current", fig6_current(study)),
        ("fig10_current", fig10_current(study)),
        ("speed_effect", speed_effect(study)),
        ("journal_orbit", journal_orbit(study)),
        ("current_spectrum", current_spectrum(study)),
        ("closed_loop", closed_loop(study)),
    ]
}

fn points(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter().copied().zip(y.iter().copied()).collect()
}

fn time_axis(study: &Study) -> Axis {
    let end = study
        .results
        .iter()
        .filter(|r| r.case.speed == SPEEDS[0])
        .map(|r| r.run.summary.duration)
        .fold(0.0, f64::max);
    Axis::linear("time t (s)", (0.0, end))
}

/// Current with the rigid links' current as a dashed reference.
fn current_series(r: &CaseResult, label: &str, color: usize) -> Vec<Series> {
    let s = &r.run.series;
    vec![
        Series::line(label, points(&s.t, &s.current), color),
        Series::line(
            "rigid, ideal joint",
            points(&s.t, &s.current_rigid),
            BLACK_LINE,
        )
        .dashed()
        .width(1),
    ]
}

fn current_range<'a>(results: impl IntoIterator<Item = &'a CaseResult>) -> (f64, f64) {
    padded_range(
        results
            .into_iter()
            .flat_map(|r| {
                r.run
                    .series
                    .current
                    .iter()
                    .chain(&r.run.series.current_rigid)
            })
            .copied(),
        0.05,
    )
}

/// Fig. 6: current over two cycles per EI, both starts; the deviation from the rigid
/// current in its own axis under each.
pub fn fig6_current(study: &Study) -> Figure {
    let starts = [
        InitialDeflection::QuasiStatic,
        InitialDeflection::Undeformed,
    ];
    let cases = |links| {
        starts.map(|start| Case {
            start,
            ..Case::paper(links, JointKind::Ideal)
        })
    };
    let flexible = &Links::all()[1..];
    let all: Vec<&CaseResult> = flexible
        .iter()
        .flat_map(|l| cases(*l))
        .map(|c| study.get(&c))
        .collect();
    // Room above the curves for the legend.
    let (lo, hi) = current_range(all.iter().copied());
    let y = Axis::linear("motor current i (A)", (lo, hi + 0.3 * (hi - lo)));
    let t = time_axis(study);
    let start_name = |start| match start {
        InitialDeflection::QuasiStatic => "quasi-static start".to_string(),
        InitialDeflection::Undeformed => {
            format!("undeformed start, ζ = {UNDEFORMED_START_DAMPING}")
        }
        InitialDeflection::Explicit => "explicit start".to_string(),
    };
    let mut panels = Vec::new();
    for links in flexible {
        let pair = cases(*links).map(|c| study.get(&c));
        for (r, start) in pair.iter().zip(starts) {
            panels.push(
                Panel::new(
                    &format!("{}, {}", links.label(), start_name(start)),
                    t.clone(),
                    y.clone(),
                )
                .with_series(current_series(r, "flexible links", 0))
                .legend(Legend::UpperMiddle),
            );
        }
        for (r, start) in pair.iter().zip(starts) {
            let dev = r.run.series.current_deviation();
            panels.push(
                Panel::new(
                    &format!("{}, {}: i − i_rigid", links.label(), start_name(start)),
                    t.clone(),
                    Axis::linear("i − i_rigid (A)", padded_range(dev.iter().copied(), 0.05)),
                )
                .with_series(vec![Series::line(
                    "flexible − rigid",
                    points(&r.run.series.t, &dev),
                    1,
                )
                .width(1)]),
            );
        }
    }
    Figure::new(
        "Fig. 6: motor current at constant crank speed 2π rad/s, ideal joint",
        2,
        panels,
    )
    .panel_size((640, 330))
}

/// Fig. 10: current with the clearance (clearance link; contact model) per link case.
pub fn fig10_current(study: &Study) -> Figure {
    let joints = [JointKind::ClearanceLink, JointKind::Contact];
    let ranges =
        joints.map(|j| current_range(Links::all().iter().map(|l| study.get(&Case::paper(*l, j)))));
    let t = time_axis(study);
    let mut panels = Vec::new();
    for links in Links::all() {
        for (joint, range) in joints.iter().zip(ranges) {
            let r = study.get(&Case::paper(links, *joint));
            let (name, color) = match joint {
                JointKind::ClearanceLink => ("clearance link (paper)", 1),
                _ => ("contact–impact", 2),
            };
            panels.push(
                Panel::new(
                    &format!("{name}, {}", links.label()),
                    t.clone(),
                    Axis::linear("motor current i (A)", range),
                )
                .with_series(current_series(r, name, color))
                .legend(Legend::LowerLeft),
            );
        }
    }
    let c = study.results[0].scenario.joint.clearance;
    Figure::new(
        &format!(
            "Fig. 10: motor current with a {} mm radial clearance at joint A, 2π rad/s",
            c * 1e3
        ),
        2,
        panels,
    )
    .panel_size((640, 330))
}

/// Flexible ripple and clearance peaks against crank speed.
pub fn speed_effect(study: &Study) -> Figure {
    let speed_axis = Axis::linear("crank speed ω (rad/s)", (0.0, SPEEDS[2] * 1.08));
    let sweep = |links, joint, value: &dyn Fn(&CaseResult) -> f64| -> Vec<(f64, f64)> {
        SPEEDS
            .iter()
            .map(|&speed| {
                (
                    speed,
                    value(study.get(&Case {
                        speed,
                        ..Case::paper(links, joint)
                    })),
                )
            })
            .collect()
    };
    let ripple: Vec<Series> = Links::all()[1..]
        .iter()
        .enumerate()
        .map(|(k, l)| {
            Series::line(
                &l.label(),
                sweep(*l, JointKind::Ideal, &|r| r.stats.deviation_from_rigid),
                k,
            )
            .with_markers()
        })
        .collect();
    let ripple_range = decade_range(
        ripple.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
        1e-12,
    );
    let peak = |r: &CaseResult| r.stats.current.max.abs().max(r.stats.current.min.abs());
    // The same colour per EI as the ripple panel; rigid links in the fourth colour.
    let mut peaks: Vec<Series> = Links::all()
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let color = if k == 0 { 3 } else { k - 1 };
            Series::line(
                &format!("clearance link, {}", l.label()),
                sweep(*l, JointKind::ClearanceLink, &peak),
                color,
            )
            .with_markers()
        })
        .collect();
    // Rigid links nearly coincide with EI = 47.4e6: drawn last and dashed, so both show.
    peaks.rotate_left(1);
    if let Some(rigid) = peaks.last_mut() {
        rigid.dashed = true;
    }
    peaks.push(
        Series::line(
            "ideal joint, rigid",
            sweep(Links::Rigid, JointKind::Ideal, &peak),
            BLACK_LINE,
        )
        .dashed()
        .with_markers(),
    );
    let compressed: Vec<String> = SPEEDS
        .iter()
        .filter(|&&speed| {
            Links::all().iter().any(|l| {
                let r = study.get(&Case {
                    speed,
                    ..Case::paper(*l, JointKind::ClearanceLink)
                });
                r.run
                    .summary
                    .clearance_link
                    .is_some_and(|c| c.compressed_fraction > 0.0)
            })
        })
        .map(|s| format!("{}", s / (2.0 * std::f64::consts::PI)))
        .collect();
    let peak_title = if compressed.is_empty() {
        "clearance: peak current max |i|".to_string()
    } else {
        format!(
            "clearance: peak current max |i| (link compressed at {} rev/s: out of its range)",
            compressed.join(", ")
        )
    };
    let peak_range = decade_range(
        peaks.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
        1e-3,
    );
    Figure::new(
        "Crank speed: flexible ripple and clearance-link current peaks (quasi-static start, two cycles)",
        2,
        vec![
            Panel::new(
                "flexibility: largest |i − i_rigid|, ideal joint",
                speed_axis.clone(),
                Axis::log("max |i − i_rigid| (A)", ripple_range),
            )
            .with_series(ripple)
            .legend(Legend::LowerRight),
            Panel::new(
                &peak_title,
                speed_axis,
                Axis::log("max |i| (A)", peak_range),
            )
            .with_series(peaks)
            .legend(Legend::LowerRight),
        ],
    )
    .panel_size((720, 480))
}

/// Orbit of the bearing centre relative to the journal centre, in units of c.
pub fn journal_orbit(study: &Study) -> Figure {
    let circle: Vec<(f64, f64)> = (0..=360)
        .map(|k| {
            let a = (k as f64).to_radians();
            (a.cos(), a.sin())
        })
        .collect();
    let mut panels = Vec::new();
    let mut reach: f64 = 1.0;
    for joint in [JointKind::ClearanceLink, JointKind::Contact] {
        for links in Links::all() {
            let r = study.get(&Case::paper(links, joint));
            let s = &r.run.series;
            let c = r.scenario.joint.clearance;
            let (orbit, name, color): (Vec<(f64, f64)>, _, _) = match joint {
                JointKind::ClearanceLink => (
                    s.alpha2.iter().map(|a| (a.cos(), a.sin())).collect(),
                    "clearance link",
                    1,
                ),
                _ => (
                    s.ex.iter()
                        .zip(&s.ey)
                        .map(|(x, y)| (x / c, y / c))
                        .collect(),
                    "contact–impact",
                    2,
                ),
            };
            reach = orbit
                .iter()
                .fold(reach, |m, p| m.max(p.0.abs()).max(p.1.abs()));
            panels.push((name, links, orbit, color));
        }
    }
    let range = (-1.15 * reach, 1.15 * reach);
    let panels = panels
        .into_iter()
        .map(|(name, links, orbit, color)| {
            Panel::new(
                &format!("{name}, {}", links.label()),
                Axis::linear("εx / c", range),
                Axis::linear("εy / c", range),
            )
            .with_series(vec![
                Series::line("|ε| = c", circle.clone(), BLACK_LINE)
                    .dashed()
                    .width(1),
                Series::line("orbit", orbit, color).width(1),
            ])
        })
        .collect();
    let c = study.results[0].scenario.joint.clearance;
    Figure::new(
        &format!(
            "Journal orbit: bearing centre relative to the journal centre, c = {} mm",
            c * 1e3
        ),
        4,
        panels,
    )
    .panel_size((430, 450))
}

/// Amplitude spectrum of `i − i_rigid` per EI, both starts, with the analytic modes.
pub fn current_spectrum(study: &Study) -> Figure {
    let mut panels = Vec::new();
    let mut spectra = Vec::new();
    let all = Links::all();
    for links in &all[1..] {
        let mut lines = Vec::new();
        for (start, color, name) in [
            (
                InitialDeflection::QuasiStatic,
                0,
                "quasi-static start".to_string(),
            ),
            (
                InitialDeflection::Undeformed,
                1,
                format!("undeformed start, ζ = {UNDEFORMED_START_DAMPING}"),
            ),
        ] {
            let r = study.get(&Case {
                start,
                ..Case::paper(*links, JointKind::Ideal)
            });
            let (f, a) = amplitude_spectrum(
                r.scenario.simulation.output_step,
                &r.run.series.current_deviation(),
            );
            lines.push(Series::line(&name, points(&f[1..], &a[1..]), color).width(1));
        }
        spectra.push((links, lines));
    }
    let range = decade_range(
        spectra
            .iter()
            .flat_map(|(_, l)| l.iter().flat_map(|s| s.points.iter().map(|p| p.1))),
        1e-10,
    );
    let output_step = study.results[0].scenario.simulation.output_step;
    let nyquist = 0.5 / output_step;
    for (links, lines) in spectra {
        let r = study.get(&Case::paper(*links, JointKind::Ideal));
        let modes = mode_frequencies(&r.model);
        let (inside, beyond): (Vec<_>, Vec<_>) = modes.iter().partition(|m| m.hz < nyquist);
        let mut markers: Vec<Marker> = inside
            .iter()
            .map(|m| Marker {
                x: m.hz,
                label: format!("{} {}: {:.1} Hz", m.link, m.mode, m.hz),
                color: BLACK_LINE,
            })
            .collect();
        // Modes above the Nyquist frequency (up to ten times it) show folded back into the
        // band: |f − k f_s| for the nearest multiple of the sampling rate f_s.
        let sampling = 2.0 * nyquist;
        markers.extend(
            beyond
                .iter()
                .filter(|m| m.hz < 10.0 * nyquist)
                .map(|m| Marker {
                    x: (m.hz - (m.hz / sampling).round() * sampling).abs(),
                    label: format!("{} {} alias ({:.0} Hz)", m.link, m.mode, m.hz),
                    color: GREY_LINE,
                }),
        );
        panels.push(
            Panel::new(
                &format!(
                    "{}: amplitude spectrum of i − i_rigid ({} modes above the {:.0} Hz Nyquist frequency)",
                    links.label(),
                    beyond.len(),
                    nyquist
                ),
                Axis::linear("frequency (Hz)", (0.0, nyquist)),
                Axis::log("amplitude (A)", range),
            )
            .with_series(lines)
            .with_markers(markers)
            .legend(Legend::LowerRight),
        );
    }
    Figure::new(
        "Current spectrum with the analytic pinned–pinned frequencies (grey: aliased)",
        1,
        panels,
    )
    .panel_size((1100, 380))
}

/// Closed-loop drive: crank speed and current against the constant-speed case.
pub fn closed_loop(study: &Study) -> Figure {
    let baseline = Links::all()[2];
    let closed = [JointKind::Ideal, JointKind::ClearanceLink].map(|joint| {
        study.get(&Case {
            drive: DriveMode::ClosedLoop,
            ..Case::paper(baseline, joint)
        })
    });
    let constant = study.get(&Case::paper(baseline, JointKind::Ideal));
    let t = time_axis(study);
    let speed: Vec<Series> = closed
        .iter()
        .zip(["ideal joint", "clearance link"])
        .enumerate()
        .map(|(k, (r, name))| {
            Series::line(name, points(&r.run.series.t, &r.run.series.omega2), k).width(1)
        })
        .chain([Series::line(
            "reference",
            vec![(t.range.0, SPEEDS[0]), (t.range.1, SPEEDS[0])],
            BLACK_LINE,
        )
        .dashed()
        .width(1)])
        .collect();
    let mut current: Vec<Series> = closed
        .iter()
        .zip(["closed loop, ideal joint", "closed loop, clearance link"])
        .enumerate()
        .map(|(k, (r, name))| {
            Series::line(name, points(&r.run.series.t, &r.run.series.current), k).width(1)
        })
        .collect();
    current.push(
        Series::line(
            "constant speed, ideal joint",
            points(&constant.run.series.t, &constant.run.series.current),
            BLACK_LINE,
        )
        .dashed()
        .width(1),
    );
    let speed_range = padded_range(
        speed.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
        0.05,
    );
    let current_range = padded_range(
        current.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
        0.05,
    );
    let g = CLOSED_LOOP_CONTROLLER;
    Figure::new(
        &format!("Beyond the paper: PI speed control, {}", baseline.label()),
        1,
        vec![
            Panel::new(
                &format!(
                    "crank speed (kp = {} V s/rad, ki = {} V/rad, limit ±{} V)",
                    g.kp, g.ki, g.voltage_limit
                ),
                t.clone(),
                Axis::linear("crank speed ω2 (rad/s)", speed_range),
            )
            .with_series(speed),
            Panel::new(
                "motor current",
                t,
                Axis::linear("motor current i (A)", current_range),
            )
            .with_series(current),
        ],
    )
    .panel_size((1100, 380))
}
