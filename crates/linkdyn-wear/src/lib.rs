//! A joint's life (`linkdyn wear`): the Archard wear of the clearance joints extrapolated
//! over operating hours, block by block.
//!
//! The wear of one run is nanometres (docs/model.md, section 3c): the life is not
//! integrated revolution by revolution but in **blocks**. At update `k`, at `h_k` hours,
//! with the worn profiles `w_k(φ)` of the wearing joints:
//!
//! 1. a run of `transient + revolutions` crank revolutions on the worn geometry `w_k`
//!    ([`block`]); the wear is tallied after the start-up only (`transient` revolutions),
//!    over the measured time `T = revolutions · 2π/|ω|`, and so are the statistics of
//!    the row (gap, current, spikes, impacts, contact force);
//! 2. each bin's depth rate `r_j = 3600 d_j / T` (the depth `d_j` the block removed;
//!    m per operating hour);
//! 3. the interval to the next update,
//!    `Δh = min(H/N, H − h_k, f · c / max_j r_j)`:
//!    at most `H/N` hours (`--update N`), and a profile that changes by at most the share
//!    `f` of the clearance `c` (`--max-change`; the updates this rule shortens are
//!    counted, `limited_by_change`);
//! 4. the Archard extrapolation at the drive speed: `w_{k+1} = w_k + Δh · r`, the worn
//!    volume `V_{k+1} = V_k + Δh · 3600 V_block / T`.
//!
//! This is forward Euler on the profile in hours: its error is first order in `Δh`,
//! which the extrapolation-convergence test measures (halving every interval). A life
//! stops early where a profile would pass the model's bound on a worn depth
//! (10 × the clearance) or a block's run fails; [`Life::stopped`] says why and when.
//! Where the bearing wears a groove narrower than the journal, the journal rests on its
//! two flanks and the contact law has several points (docs/model.md, section 3c): the
//! rows give its margin (`groove_margin`, [`convexity`]).
//!
//! A row's **spikes** are the excursions of the current from the current that rigid
//! links with an ideal joint would draw at the same crank angle (`current_rigid`) beyond
//! the share `spike` of that current's range over the block: the impacts' current
//! spikes, counted per revolution; the threshold does not change with the wear.

pub mod block;
pub mod folder;
pub mod report;

use linkdyn::joint::JointModel;
use linkdyn::model::Model;
use linkdyn::scenario::{JointSpec, Scenario};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::sync::atomic::AtomicBool;

pub use block::{Block, BlockJoint};

/// The model's bound on a worn depth, as a share of the clearance (a profile deeper than
/// this is refused by the contact law).
pub const MAX_DEPTH_RATIO: f64 = 10.0;

/// Why a life could not be simulated or written.
#[derive(Clone, Debug, PartialEq)]
pub enum WearError {
    /// A setting or the scenario is not a life that can be simulated.
    Setup(String),
    /// A file could not be read or written.
    File { path: String, message: String },
    /// Cancelled (Ctrl-C) before the update `update`; the rows before it are kept.
    Cancelled { update: usize },
}

impl fmt::Display for WearError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WearError::Setup(m) => f.write_str(m),
            WearError::File { path, message } => write!(f, "{path}: {message}"),
            WearError::Cancelled { update } => write!(
                f,
                "cancelled before update {update}; the updates before it are kept, and the same command resumes"
            ),
        }
    }
}

impl std::error::Error for WearError {}

/// How a life is simulated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Operating hours to simulate `H`.
    pub hours: f64,
    /// Updates at least `N`: no interval is longer than `H/N`.
    pub updates: usize,
    /// Largest change of a profile in one update, as a share `f` of the clearance.
    pub max_change: f64,
    /// Revolutions of each block's start-up, left out of its wear and statistics.
    pub transient: f64,
    /// Revolutions of each block measured after the start-up.
    pub revolutions: f64,
    /// The spike threshold, as a share of the range of `current_rigid` over the block.
    pub spike: f64,
    /// The width (degrees) of the periodic moving average applied to a block's depth
    /// rates before they are extrapolated (0: none). A block samples the contact angles
    /// of a few revolutions only; extrapolated over hours, that sampling noise becomes a
    /// rough surface of narrow grooves between which the journal wedges (the contact
    /// law's several points, and slower runs). The average
    /// keeps the volume exactly.
    #[serde(default)]
    pub smooth: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            hours: 1000.0,
            updates: 20,
            max_change: 0.05,
            transient: 1.0,
            revolutions: 5.0,
            spike: 0.25,
            smooth: 30.0,
        }
    }
}

impl Settings {
    /// Each setting within its range, or the error naming it, its value and the rule.
    pub fn check(&self) -> Result<(), WearError> {
        let bad = |name: &str, value: String, rule: &str| {
            Err(WearError::Setup(format!("{name} {value}: expected {rule}")))
        };
        if !(self.hours.is_finite() && self.hours > 0.0 && self.hours <= 1e7) {
            return bad(
                "--hours",
                self.hours.to_string(),
                "operating hours above 0 and at most 1e7",
            );
        }
        if !(1..=100_000).contains(&self.updates) {
            return bad("--update", self.updates.to_string(), "1 to 100000 updates");
        }
        if !(self.max_change.is_finite() && self.max_change > 0.0 && self.max_change <= 1.0) {
            return bad(
                "--max-change",
                self.max_change.to_string(),
                "a share of the clearance above 0 and at most 1",
            );
        }
        if !(self.transient.is_finite() && (0.0..=1e3).contains(&self.transient)) {
            return bad(
                "--transient",
                self.transient.to_string(),
                "0 to 1000 revolutions",
            );
        }
        if !(self.revolutions.is_finite() && self.revolutions >= 0.5 && self.revolutions <= 1e4) {
            return bad(
                "--revolutions",
                self.revolutions.to_string(),
                "0.5 to 10000 revolutions per block",
            );
        }
        if !(self.smooth.is_finite() && (0.0..=180.0).contains(&self.smooth)) {
            return bad(
                "--smooth",
                self.smooth.to_string(),
                "a width of 0 to 180 degrees",
            );
        }
        if !(self.spike.is_finite() && self.spike > 0.0 && self.spike <= 10.0) {
            return bad(
                "--spike",
                self.spike.to_string(),
                "a share of the rigid current's range above 0 and at most 10",
            );
        }
        Ok(())
    }
}

/// A wearing contact joint of the scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WornJoint {
    /// Its name (`A` for the four-bar's default `joint.*`).
    pub name: String,
    /// Its index among the model's joint laws (the columns' naming rule).
    pub site: usize,
    /// Its radial clearance `c` (m).
    pub clearance: f64,
    /// Its journal's radius `R_j` (m): the bearing's is `R_j + c`.
    pub journal_radius: f64,
    /// Its bins `N`.
    pub bins: usize,
    /// The scenario key prefix of its spec (`joint` or `clearances.<name>`).
    pub prefix: String,
}

impl WornJoint {
    /// The angles of the bins' centres `(j + ½) 2π/N` (rad, bearing frame).
    pub fn angles(&self) -> Vec<f64> {
        let width = 2.0 * std::f64::consts::PI / self.bins as f64;
        (0..self.bins).map(|j| (j as f64 + 0.5) * width).collect()
    }

    /// The column `base` of this joint by the time series' naming rule (the first joint
    /// law unprefixed, the others `<name>_base`).
    pub fn column(&self, base: &str) -> String {
        linkdyn::output::joint_column(self.site, &format!("{}_", self.name), base)
    }
}

/// The wearing contact joints of `scenario` and their starting profiles (the scenario's
/// `wear.profile`, or a round bearing), or why it has none.
pub fn worn_joints(scenario: &Scenario) -> Result<(Vec<WornJoint>, Vec<Vec<f64>>), WearError> {
    let model = Model::new(scenario).map_err(|e| WearError::Setup(e.to_string()))?;
    let mut joints = Vec::new();
    let mut profiles = Vec::new();
    for (site, law) in model.joint_laws.iter().enumerate() {
        let JointModel::Contact(contact) = &law.law else {
            continue;
        };
        let Some(wear) = contact.wearing() else {
            continue;
        };
        let name = model.mechanism.topology.joints[law.at].name.clone();
        let prefix = if scenario.clearances.contains_key(&name) {
            format!("clearances.{name}")
        } else {
            "joint".to_string()
        };
        joints.push(WornJoint {
            name,
            site,
            clearance: contact.clearance,
            journal_radius: contact.journal_radius,
            bins: wear.bins(),
            prefix,
        });
        profiles.push(wear.profile.clone());
    }
    if joints.is_empty() {
        return Err(WearError::Setup(
            "the scenario has no wearing joint: a life needs a contact joint (joint.model = \"contact\") with joint.wear.coefficient, joint.wear.hardness and joint.wear.length set (or the same keys under clearances.<joint>)".into(),
        ));
    }
    Ok((joints, profiles))
}

/// The spec of `joint` in `scenario` (`joint.*` or `clearances.<name>`).
fn spec_mut<'s>(scenario: &'s mut Scenario, joint: &WornJoint) -> &'s mut JointSpec {
    match scenario.clearances.get_mut(&joint.name) {
        Some(spec) => spec,
        None => &mut scenario.joint,
    }
}

/// `scenario` with the worn `profiles` of `joints` (at the bins' centres, so that the
/// model's resampling gives them back exactly).
pub fn worn_scenario(scenario: &Scenario, joints: &[WornJoint], profiles: &[Vec<f64>]) -> Scenario {
    let mut s = scenario.clone();
    for (joint, profile) in joints.iter().zip(profiles) {
        let spec = spec_mut(&mut s, joint);
        spec.wear.profile = None;
        spec.wear.profile_points = Some(
            joint
                .angles()
                .into_iter()
                .zip(profile.iter().copied())
                .collect(),
        );
    }
    s
}

/// One update of a life: where it stood, what its block measured, and the interval to
/// the next (`wear.csv`'s row).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The update's index (0 at the start).
    pub update: usize,
    /// Operating hours at the update.
    pub hours: f64,
    /// Hours to the next update (0 for the last).
    pub interval: f64,
    /// Whether `--max-change` shortened the interval below `H/N` (and the end).
    pub limited_by_change: bool,
    /// The worn volume of each joint up to the update (m³).
    pub volume: Vec<f64>,
    /// What the block on the update's profiles measured.
    pub block: Block,
    /// The checksum of the profiles the block ran on ([`profile_digest`]).
    pub profile_checksum: String,
}

/// The checksum of a set of profiles (each depth's bits), tying a row to its profile file.
pub fn profile_digest(profiles: &[Vec<f64>]) -> String {
    let bytes: Vec<u8> = profiles
        .iter()
        .flatten()
        .flat_map(|d| d.to_bits().to_le_bytes())
        .collect();
    linkdyn_io::digest(&bytes)
}

/// A life so far: its joints, its rows, the profiles of the next update and why it
/// stopped, if it did.
#[derive(Clone, Debug, PartialEq)]
pub struct Life {
    /// The wearing joints.
    pub joints: Vec<WornJoint>,
    /// The updates done.
    pub rows: Vec<Row>,
    /// The profiles of each update (index as `rows`), and of the next one at the end.
    pub profiles: Vec<Vec<Vec<f64>>>,
    /// Why the life ended before `hours`, if it did.
    pub stopped: Option<String>,
}

impl Life {
    /// A life at hour 0 on the scenario's own profiles.
    pub fn start(scenario: &Scenario) -> Result<Life, WearError> {
        let (joints, profiles) = worn_joints(scenario)?;
        Ok(Life {
            joints,
            rows: Vec::new(),
            profiles: vec![profiles],
            stopped: None,
        })
    }

    /// Whether the life is over: its last row is at the end (no interval after it), or
    /// it stopped.
    pub fn done(&self) -> bool {
        self.stopped.is_some() || self.rows.last().is_some_and(|r| r.interval == 0.0)
    }

    /// The hours of the next update.
    pub fn hours(&self) -> f64 {
        self.rows.last().map_or(0.0, |r| r.hours + r.interval)
    }

    /// The worn volumes at the next update (m³).
    fn volumes(&self) -> Vec<f64> {
        match self.rows.last() {
            None => vec![0.0; self.joints.len()],
            Some(r) => r
                .volume
                .iter()
                .zip(&r.block.joints)
                .map(|(v, j)| v + r.interval * j.volume_rate)
                .collect(),
        }
    }

    /// The next update: its block on the current profiles, the interval and the
    /// extrapolated profiles; its row. `cancel` stops the block's run.
    pub fn advance(
        &mut self,
        scenario: &Scenario,
        settings: &Settings,
        cancel: &AtomicBool,
    ) -> Result<&Row, WearError> {
        let update = self.rows.len();
        let hours = self.hours();
        let current = self.profiles[update].clone();
        let worn = worn_scenario(scenario, &self.joints, &current);
        let block = match block::run(&worn, &self.joints, settings, cancel) {
            Ok(block) => block,
            Err(block::BlockError::Cancelled) => return Err(WearError::Cancelled { update }),
            Err(block::BlockError::Failed(m)) if update == 0 => {
                return Err(WearError::Setup(format!(
                    "the first block (the unworn joint) failed: {m}"
                )))
            }
            Err(block::BlockError::Failed(m)) => {
                // The rows so far stand; the last one ends the life.
                self.stopped = Some(format!(
                    "at {hours:.3} h (update {update}) the block on the worn profile failed: {m}"
                ));
                if let Some(last) = self.rows.last_mut() {
                    last.interval = 0.0;
                }
                self.profiles.truncate(update);
                return Ok(self.rows.last().expect("a row before the failed update"));
            }
        };
        let remaining = settings.hours - hours;
        let uniform = settings.hours / settings.updates as f64;
        let rates: Vec<Vec<f64>> = block
            .joints
            .iter()
            .map(|b| smoothed(&b.depth_rate, settings.smooth))
            .collect();
        let fastest = self
            .joints
            .iter()
            .zip(&rates)
            .map(|(j, r)| r.iter().copied().fold(0.0, f64::max) / j.clearance)
            .fold(0.0, f64::max);
        let by_change = if fastest > 0.0 {
            settings.max_change / fastest
        } else {
            f64::INFINITY
        };
        // The end is reached within round-off of the sum of the intervals; an interval
        // that would leave a sliver of an update ends on H instead.
        let slack = 1e-9 * settings.hours;
        let mut interval = uniform.min(by_change).min(remaining);
        if remaining <= slack {
            interval = 0.0;
        } else if remaining - interval <= slack {
            interval = remaining;
        }
        let limited_by_change = by_change < uniform.min(remaining);
        let next: Vec<Vec<f64>> = current
            .iter()
            .zip(&rates)
            .map(|(w, rate)| w.iter().zip(rate).map(|(w, r)| w + interval * r).collect())
            .collect();
        let unfit = unfit_profile(&self.joints, &next);
        let mut row = Row {
            update,
            hours,
            interval,
            limited_by_change,
            volume: self.volumes(),
            block,
            profile_checksum: profile_digest(&current),
        };
        if let Some(why) = unfit {
            row.interval = 0.0;
            self.stopped = Some(format!("at {hours:.3} h the next update would {why}"));
        } else if interval > 0.0 {
            self.profiles.push(next);
        }
        self.rows.push(row);
        Ok(self.rows.last().expect("a row was pushed"))
    }
}

/// Why the extrapolated `profiles` (one per joint) cannot be worn, if they cannot: a depth
/// beyond [`MAX_DEPTH_RATIO`] × the clearance (the model's bound: the joint is worn out),
/// or below 0. A depth falls only where a bin's rate is negative: where a contact's
/// overlap correction between two flanks (a minimum of the reach, of negative force,
/// docs/model.md section 3c) takes back more there than its flanks deposit. Nothing is
/// clipped: the life stops there, with the bin named.
pub fn unfit_profile(joints: &[WornJoint], profiles: &[Vec<f64>]) -> Option<String> {
    for (joint, profile) in joints.iter().zip(profiles) {
        let bound = MAX_DEPTH_RATIO * joint.clearance;
        if profile.iter().any(|d| *d > bound) {
            return Some(format!(
                "wear joint {}'s bearing deeper than {MAX_DEPTH_RATIO} × its clearance ({bound:.3e} m), the model's bound on a worn depth: the joint is worn out",
                joint.name
            ));
        }
        let width = 360.0 / profile.len() as f64;
        if let Some((k, d)) = profile.iter().enumerate().find(|(_, d)| **d < 0.0) {
            return Some(format!(
                "leave joint {}'s bearing a negative depth ({d:.3e} m in bin {k}, at {:.2}°): its depth rate there is negative, where the overlap correction between two contact flanks takes back more than they deposit (a limit of the multi-point wear tally); smooth the rates (--smooth) or take shorter updates",
                joint.name,
                (k as f64 + 0.5) * width
            ));
        }
    }
    None
}

/// How far the worn bearing is from a groove the journal bridges (`wear.csv`'s
/// `groove_margin`): the least over the
/// circle (four points a bin) of `(c + w + w'') / (c + w)` (1 for a round bearing).
///
/// The journal's centre stays in the set `{ε : ε·e(φ) ≤ c + w(φ) for every φ}`, whose
/// support function is `h = c + w`; where `h + h'' < 0` (the bottom of a groove
/// narrower than the journal, `w'' < −(c + w)`) the journal cannot reach the surface and
/// rests on the groove's two flanks at once (the contact law then has several points,
/// docs/model.md section 3c). The same
/// condition holds in the bearing's real geometry to first order in `c / R_j`: a groove
/// whose radius of curvature is below the journal's. Also the angle (rad, bearing
/// frame) of the least.
pub fn convexity(clearance: f64, profile: &[f64]) -> (f64, f64) {
    let worn = linkdyn::joint::Wear {
        rate: 0.0,
        length: 0.0,
        profile: profile.to_vec(),
    };
    let points = 4 * profile.len();
    (0..points)
        .map(|k| {
            let phi = (k as f64 + 0.5) * 2.0 * std::f64::consts::PI / points as f64;
            let (w, _, ddw) = worn.depth(phi);
            ((clearance + w + ddw) / (clearance + w), phi)
        })
        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a })
}

/// The periodic moving average of `values` over `degrees` of the circle (the bins
/// within half the width either side, the two end bins weighted by the share the width
/// covers); `values` unchanged for a width under one bin. The sum is kept.
pub fn smoothed(values: &[f64], degrees: f64) -> Vec<f64> {
    let n = values.len();
    let width = degrees / 360.0 * n as f64;
    if n == 0 || width <= 1.0 {
        return values.to_vec();
    }
    let half = (width - 1.0) / 2.0;
    let whole = half.floor() as isize;
    let part = half - whole as f64;
    (0..n as isize)
        .map(|j| {
            let at = |k: isize| values[(j + k).rem_euclid(n as isize) as usize];
            let mut sum: f64 = (-whole..=whole).map(at).sum();
            sum += part * (at(-whole - 1) + at(whole + 1));
            sum / width
        })
        .collect()
}

/// Simulate the life of `scenario` from `life` on until it is done ([`Life::done`]),
/// calling `saved` after each update (the folder writes it there).
pub fn simulate(
    scenario: &Scenario,
    settings: &Settings,
    life: &mut Life,
    cancel: &AtomicBool,
    saved: &mut dyn FnMut(&Life) -> Result<(), WearError>,
) -> Result<(), WearError> {
    settings.check()?;
    while !life.done() {
        life.advance(scenario, settings, cancel)?;
        saved(life)?;
    }
    Ok(())
}

/// A life from a scenario file's text (`origin` names it; relative profile paths are
/// taken from its folder) with `sets`, into the folder `out`: resumed where the folder
/// holds the same life, simulated to its end, then reported; `on_update` is called after
/// each update. The files of the folder's report ([`report::write`]) and its tables.
pub fn run_life(
    (text, origin, sets): (&str, &str, &[String]),
    settings: &Settings,
    tolerance: Option<f64>,
    out: &std::path::Path,
    cancel: &AtomicBool,
    on_update: &mut dyn FnMut(&Life),
) -> Result<Vec<std::path::PathBuf>, WearError> {
    settings.check()?;
    if let Some(g) = tolerance {
        if !(g.is_finite() && g > 0.0) {
            return Err(WearError::Setup(format!(
                "--tolerance {g}: expected a gap above 0 m"
            )));
        }
    }
    let scenario = linkdyn_io::parse_scenario(text, origin, sets)
        .map_err(|e| WearError::Setup(e.to_string()))?;
    let fresh = Life::start(&scenario)?;
    let plan = folder::Plan::new(text, origin, sets, settings, &fresh.joints);
    let (dir, held) = folder::Folder::open(out, &plan)?;
    let mut life = held.unwrap_or(fresh);
    if !life.rows.is_empty() {
        on_update(&life);
    }
    simulate(&scenario, settings, &mut life, cancel, &mut |life| {
        dir.save(life)?;
        on_update(life);
        Ok(())
    })?;
    let mut files = vec![
        out.join("plan.json"),
        out.join("wear.csv"),
        out.join("rows.json"),
        out.join("profiles"),
    ];
    files.extend(report::write(
        out,
        &life,
        settings,
        tolerance,
        (text, origin, sets),
    )?);
    Ok(files)
}
