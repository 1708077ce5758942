//! The cases of the study: the source paper's (Fig. 6: rigid links and three flexural
//! rigidities with an ideal joint; Fig. 10: the same with the clearance link), the two
//! starts the paper leaves open, a speed sweep, and two studies beyond the paper (the
//! contact–impact joint, the closed-loop drive).

use linkdyn::scenario::{ControllerSpec, DriveMode, InitialDeflection, JointKind, Scenario};
use std::f64::consts::PI;

/// The paper's flexural rigidities of every moving link (N m²), with their labels:
/// flexible (E × 5e-2), the baseline, nearly rigid (E × 1e3).
pub const FLEXURAL_RIGIDITIES: [(f64, &str); 3] =
    [(2.37e3, "2.37e3"), (47.4e3, "47.4e3"), (47.4e6, "47.4e6")];

/// Crank speeds of the speed panel (rad/s): 1, 3 and 5 revolutions per second.
pub const SPEEDS: [f64; 3] = [2.0 * PI, 6.0 * PI, 10.0 * PI];

/// Modal damping ratio ζ of the undeformed start: undamped, the nearly rigid links
/// would ring at tens of kHz for ever.
pub const UNDEFORMED_START_DAMPING: f64 = 0.002;

/// PI gains of the closed-loop cases: stiff enough that the crank speed stays within
/// about 1 % of the reference with rigid links, within the motor's ±100 V.
pub const CLOSED_LOOP_CONTROLLER: ControllerSpec = ControllerSpec {
    kp: 1000.0,
    ki: 10_000.0,
    voltage_limit: 100.0,
};

/// Relative tolerance of the contact model's convergence check (rigid links): impact
/// sequences amplify small differences, and this rerun shows by how much.
pub const CONVERGENCE_CHECK_RTOL: f64 = 1e-11;

/// Step limit of the cases with a raised cut-off ([`Case::mode_cutoff_hz`]).
pub const RESOLVED_MAX_STEPS: usize = 20_000_000;

/// Revolutions simulated per case by `--quick` (for tests).
pub const QUICK_CYCLES: f64 = 0.1;

/// The links of a case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Links {
    Rigid,
    /// Every moving link flexible with this flexural rigidity (N m²) and label.
    Flexible(f64, &'static str),
}

impl Links {
    /// Rigid links and the paper's three flexural rigidities, in the paper's order.
    pub fn all() -> [Links; 4] {
        let [a, b, c] = FLEXURAL_RIGIDITIES.map(|(ei, name)| Links::Flexible(ei, name));
        [Links::Rigid, a, b, c]
    }

    /// `rigid` or `EI = 2.37e3 N m²`.
    pub fn label(&self) -> String {
        match self {
            Links::Rigid => "rigid".to_string(),
            Links::Flexible(_, name) => format!("EI = {name} N m²"),
        }
    }

    fn id(&self) -> String {
        match self {
            Links::Rigid => "rigid".to_string(),
            Links::Flexible(_, name) => format!("ei{name}"),
        }
    }
}

/// The groups of cases, in report order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    Fig6QuasiStatic,
    Fig6Undeformed,
    Fig10,
    Contact,
    Speed,
    ClosedLoop,
}

impl Group {
    pub const ALL: [Group; 6] = [
        Group::Fig6QuasiStatic,
        Group::Fig6Undeformed,
        Group::Fig10,
        Group::Contact,
        Group::Speed,
        Group::ClosedLoop,
    ];

    /// Section title.
    pub fn title(&self) -> &'static str {
        match self {
            Group::Fig6QuasiStatic => "Fig. 6: ideal joint, quasi-static start",
            Group::Fig6Undeformed => "Fig. 6: ideal joint, undeformed start",
            Group::Fig10 => "Fig. 10: clearance link",
            Group::Contact => "Beyond the paper: contact–impact joint",
            Group::Speed => "Crank speed",
            Group::ClosedLoop => "Beyond the paper: closed-loop drive",
        }
    }
}

/// One case of the study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Case {
    pub links: Links,
    pub joint: JointKind,
    pub start: InitialDeflection,
    /// Crank speed (rad/s).
    pub speed: f64,
    pub drive: DriveMode,
    /// Relative tolerance when not the default.
    pub rtol: Option<f64>,
}

impl Case {
    /// The paper's setting: constant speed 2π rad/s, quasi-static start.
    pub fn paper(links: Links, joint: JointKind) -> Self {
        Case {
            links,
            joint,
            start: InitialDeflection::QuasiStatic,
            speed: SPEEDS[0],
            drive: DriveMode::ConstantSpeed,
            rtol: None,
        }
    }

    /// Relative cost, for scheduling the longest runs first (measured ranking: flexible
    /// links with contact, then flexible links with the clearance link above 1 rev/s, then
    /// the undeformed starts, then the rest).
    pub fn expected_cost(&self) -> u32 {
        let flexible = self.links != Links::Rigid;
        let tight = u32::from(self.rtol.is_some());
        if self.mode_cutoff_hz().is_some() {
            return 200;
        }
        match (flexible, self.joint) {
            (true, JointKind::Contact) => 100,
            (true, JointKind::ClearanceLink) if self.speed != SPEEDS[0] => 50,
            _ if self.start == InitialDeflection::Undeformed => 10,
            (false, JointKind::Contact) => 5 + 20 * tight,
            (true, _) => 3,
            (false, _) => 1,
        }
    }

    /// The group the case belongs to.
    pub fn group(&self) -> Group {
        if self.drive != DriveMode::ConstantSpeed {
            Group::ClosedLoop
        } else if self.speed != SPEEDS[0] {
            Group::Speed
        } else if self.start == InitialDeflection::Undeformed {
            Group::Fig6Undeformed
        } else {
            match self.joint {
                JointKind::Ideal => Group::Fig6QuasiStatic,
                JointKind::ClearanceLink => Group::Fig10,
                JointKind::Contact => Group::Contact,
            }
        }
    }

    /// File-name identifier, e.g. `clearance-link_ei47.4e3_6pi`.
    pub fn id(&self) -> String {
        let mut id = String::new();
        if self.drive != DriveMode::ConstantSpeed {
            id.push_str(drive_name(self.drive));
            id.push('_');
        }
        id.push_str(joint_name(self.joint));
        id.push('_');
        id.push_str(&self.links.id());
        if self.start == InitialDeflection::Undeformed {
            id.push_str("_undeformed");
        }
        if self.speed != SPEEDS[0] {
            id.push_str(&format!("_{}pi", (self.speed / PI).round()));
        }
        if let Some(rtol) = self.rtol {
            id.push_str(&format!("_rtol{rtol:e}"));
        }
        id
    }

    /// Human-readable description, e.g. `clearance link, EI = 47.4e3 N m², 3 rev/s`.
    pub fn label(&self) -> String {
        let mut parts = vec![joint_name(self.joint).replace('-', " "), self.links.label()];
        if self.start == InitialDeflection::Undeformed {
            parts.push(format!("undeformed start, ζ = {UNDEFORMED_START_DAMPING}"));
        }
        if self.speed != SPEEDS[0] {
            parts.push(format!("{} rev/s", self.speed / (2.0 * PI)));
        }
        if self.drive != DriveMode::ConstantSpeed {
            parts.push(drive_name(self.drive).replace('-', " "));
        }
        if let Some(rtol) = self.rtol {
            parts.push(format!("rtol {rtol:e}"));
        }
        parts.join(", ")
    }

    /// The case's scenario: the paper baseline with this case's settings; `quick` runs
    /// [`QUICK_CYCLES`] revolutions.
    pub fn scenario(&self, quick: bool) -> Scenario {
        let mut s = match self.links {
            Links::Rigid => Scenario::rigid(),
            Links::Flexible(ei, _) => Scenario::flexible(ei),
        };
        s.joint.model = self.joint;
        s.drive.speed = self.speed;
        s.drive.mode = self.drive;
        s.initial.deflection = self.start;
        if self.start == InitialDeflection::Undeformed {
            s.set_all_links(|l| l.modal_damping = UNDEFORMED_START_DAMPING);
        }
        if self.drive == DriveMode::ClosedLoop {
            s.drive.controller = CLOSED_LOOP_CONTROLLER;
        }
        if let Some(rtol) = self.rtol {
            s.simulation.rtol = rtol;
        }
        if quick {
            s.simulation.cycles = QUICK_CYCLES;
        }
        if let Some(cutoff) = self.mode_cutoff_hz() {
            s.simulation.mode_cutoff = Some(cutoff);
            s.simulation.max_steps = Some(RESOLVED_MAX_STEPS);
        }
        s
    }

    /// The cut-off of the cases whose events excite modes above the automatic one: the
    /// highest mode that the automatic run of the case damps by more than 1 % of its
    /// ripple (its warning), measured: the contact joint at 1 rev/s and the clearance
    /// link at 3 and 5 rev/s, where the impacts and the snapping link ring the links.
    pub fn mode_cutoff_hz(&self) -> Option<f64> {
        let Links::Flexible(_, name) = self.links else {
            return None;
        };
        let cutoff = match (self.joint, name, (self.speed / PI).round() as i32) {
            (JointKind::Contact, "2.37e3", 2) => 4522.0,
            (JointKind::Contact, "47.4e3", 2) => 8988.0,
            (JointKind::ClearanceLink, "2.37e3", 6 | 10) => 4522.0,
            (JointKind::ClearanceLink, "47.4e3", 6) => 8988.0,
            (JointKind::ClearanceLink, "47.4e3", 10) => 20223.0,
            _ => return None,
        };
        (self.drive == DriveMode::ConstantSpeed).then_some(cutoff)
    }
}

/// The joint model's name as written in scenario files.
pub fn joint_name(joint: JointKind) -> &'static str {
    match joint {
        JointKind::Ideal => "ideal",
        JointKind::ClearanceLink => "clearance-link",
        JointKind::Contact => "contact",
    }
}

/// The drive mode's name as written in scenario files.
pub fn drive_name(drive: DriveMode) -> &'static str {
    match drive {
        DriveMode::ConstantSpeed => "constant-speed",
        DriveMode::ClosedLoop => "closed-loop",
        DriveMode::Voltage => "voltage",
    }
}

/// Every case of the study, in report order: Fig. 6 (quasi-static, then undeformed
/// start), Fig. 10 (clearance link), the contact model, the speed sweep, the closed loop.
pub fn study_cases() -> Vec<Case> {
    let mut cases = Vec::new();
    for links in Links::all() {
        cases.push(Case::paper(links, JointKind::Ideal));
    }
    for links in &Links::all()[1..] {
        cases.push(Case {
            start: InitialDeflection::Undeformed,
            ..Case::paper(*links, JointKind::Ideal)
        });
    }
    for joint in [JointKind::ClearanceLink, JointKind::Contact] {
        for links in Links::all() {
            cases.push(Case::paper(links, joint));
        }
    }
    cases.push(Case {
        rtol: Some(CONVERGENCE_CHECK_RTOL),
        ..Case::paper(Links::Rigid, JointKind::Contact)
    });
    for speed in &SPEEDS[1..] {
        for joint in [JointKind::Ideal, JointKind::ClearanceLink] {
            for links in Links::all() {
                cases.push(Case {
                    speed: *speed,
                    ..Case::paper(links, joint)
                });
            }
        }
    }
    let baseline = Links::all()[2];
    for joint in [JointKind::Ideal, JointKind::ClearanceLink] {
        cases.push(Case {
            drive: DriveMode::ClosedLoop,
            ..Case::paper(baseline, joint)
        });
    }
    cases
}

#[cfg(test)]
mod tests {
    use super::*;
    use linkdyn::model::Model;
    use std::collections::HashSet;

    /// `linkdyn paper` lists the cases in lines of 80 columns: a 36-column id field.
    #[test]
    fn ids_fit_the_listing() {
        for case in study_cases() {
            assert!(case.id().chars().count() <= 36, "{}", case.id());
        }
    }

    #[test]
    fn ids_are_unique_and_scenarios_valid() {
        let cases = study_cases();
        assert_eq!(cases.len(), 4 + 3 + 8 + 1 + 16 + 2);
        let ids: HashSet<String> = cases.iter().map(Case::id).collect();
        assert_eq!(ids.len(), cases.len());
        for c in &cases {
            Model::new(&c.scenario(false)).unwrap_or_else(|e| panic!("{}: {e}", c.id()));
        }
        assert!(ids.contains("ideal_rigid"));
        assert!(ids.contains("ideal_ei2.37e3_undeformed"));
        assert!(ids.contains("clearance-link_ei47.4e6_10pi"));
        assert!(ids.contains("closed-loop_clearance-link_ei47.4e3"));
        assert!(ids.contains("contact_rigid_rtol1e-11"));
    }

    #[test]
    fn scenarios_carry_the_case_settings() {
        let c = Case {
            start: InitialDeflection::Undeformed,
            ..Case::paper(Links::all()[1], JointKind::Ideal)
        };
        let s = c.scenario(true);
        assert_eq!(s.links.coupler.flexural_rigidity, 2.37e3);
        assert_eq!(s.links.rocker.modal_damping, UNDEFORMED_START_DAMPING);
        assert_eq!(s.simulation.cycles, QUICK_CYCLES);
        assert_eq!(
            Case::paper(Links::Rigid, JointKind::Ideal).scenario(false),
            Scenario::rigid()
        );
        // The contact cases resolve the modes their impacts ring.
        let contact = Case::paper(Links::all()[2], JointKind::Contact).scenario(false);
        assert_eq!(contact.simulation.mode_cutoff, Some(8988.0));
        assert_eq!(
            Case::paper(Links::all()[2], JointKind::Ideal)
                .scenario(false)
                .simulation
                .mode_cutoff,
            None
        );
    }
}
