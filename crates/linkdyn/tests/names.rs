//! A custom mechanism's names: the documented rule (letters, digits, `-` or `_`; they name
//! keys and output columns) is enforced, and no two output columns of a run may have the
//! same name (a joint `joint` repeated the four-bar's `joint_force_x`, joints `A` and
//! `A_force` both gave `A_force_x`, and a reader by name got the wrong joint's force).

use linkdyn::model::Model;
use linkdyn::scenario::Scenario;
use linkdyn::simulation::simulate;

/// The six-bar template with body `old` renamed `new` (in its joints' anchors too).
fn rename_body(s: &mut Scenario, old: &str, new: &str) {
    for b in s.bodies.iter_mut().filter(|b| b.name == old) {
        b.name = new.into();
    }
    for j in &mut s.joints {
        for anchor in [&mut j.journal, &mut j.bearing].into_iter().flatten() {
            if anchor.body == old {
                anchor.body = new.into();
            }
        }
    }
}

fn rename_joint(s: &mut Scenario, old: &str, new: &str) {
    for j in s.joints.iter_mut().filter(|j| j.name == old) {
        j.name = new.into();
    }
}

fn error(s: &Scenario) -> String {
    match Model::new(s) {
        Ok(_) => panic!(
            "accepted: {:?}",
            s.joints.iter().map(|j| &j.name).collect::<Vec<_>>()
        ),
        Err(e) => e.to_string(),
    }
}

fn assert_contains(message: &str, parts: &[&str]) {
    for p in parts {
        assert!(message.contains(p), "{message:?} lacks {p:?}");
    }
}

/// Every character outside the rule is refused, in a joint's name and in a body's, with
/// the key, the name escaped as a Rust string (no raw control or direction character in
/// the message) and the rule.
#[test]
fn names_outside_the_rule_are_refused() {
    for (c, escaped) in [
        (',', ","),
        ('\n', "\\n"),
        ('\t', "\\t"),
        ('\0', "\\0"),
        ('\u{1b}', "\\u{1b}"),
        ('<', "<"),
        ('"', "\\\""),
        ('/', "/"),
        ('.', "."),
        (' ', " "),
        ('\u{202e}', "\\u{202e}"),
    ] {
        let mut s = Scenario::six_bar();
        rename_joint(&mut s, "D", &format!("D{c}x"));
        let message = error(&s);
        assert_contains(
            &message,
            &[
                &format!("joints[4].name = \"D{escaped}x\""),
                "must be a word (letters, digits, - or _)",
            ],
        );
        assert!(
            !message.contains(c) || c.is_ascii_graphic() || c == ' ',
            "{message:?}"
        );
        let mut s = Scenario::six_bar();
        rename_body(&mut s, "output", &format!("out{c}"));
        assert_contains(
            &error(&s),
            &[
                &format!("bodies[4].name = \"out{escaped}\""),
                "must be a word",
            ],
        );
    }
    let mut s = Scenario::six_bar();
    rename_joint(&mut s, "D", "");
    assert_contains(&error(&s), &["joints[4].name = \"\": must be a word"]);
    // A long name is cut in the message.
    let mut s = Scenario::six_bar();
    rename_joint(&mut s, "D", &format!("{}\n", "x".repeat(1000)));
    let message = error(&s);
    assert!(message.len() < 300, "{message}");
    assert_contains(&message, &["(1001 characters)"]);
}

/// Two columns of one name are refused when the model is built, naming the key, the
/// column and where else it comes from.
#[test]
fn colliding_column_names_are_refused() {
    // The four-bar's joint force columns.
    let mut s = Scenario::six_bar();
    rename_joint(&mut s, "D", "joint");
    assert_contains(
        &error(&s),
        &[
            "joints.joint.name = \"joint\"",
            "output column \"joint_force_x\"",
            "a built-in column",
        ],
    );
    // A joint's columns and another joint's.
    let mut s = Scenario::six_bar();
    rename_joint(&mut s, "D", "A_force");
    assert_contains(
        &error(&s),
        &[
            "joints.A_force.name = \"A_force\"",
            "output column \"A_force_x\"",
            "joint \"A\" also gives",
        ],
    );
    // A body's and a joint's: theta_<body> and <joint>_x.
    let mut s = Scenario::six_bar();
    rename_body(&mut s, "output", "x");
    rename_joint(&mut s, "O6", "theta");
    assert_contains(
        &error(&s),
        &["joints.theta.name", "\"theta_x\"", "body \"x\" also gives"],
    );
    // Names that only resemble each other's columns run: joint "w_a" gives w_a_x, body
    // "a" theta_a and omega_a.
    let mut s = Scenario::six_bar();
    rename_joint(&mut s, "D", "w_a");
    rename_body(&mut s, "output", "a");
    assert!(Model::new(&s).is_ok());
}

/// Names within the rule, letters beyond ASCII included, still run, and each column is
/// its own body's or joint's.
#[test]
fn names_within_the_rule_run() {
    let mut s = Scenario::six_bar();
    rename_body(&mut s, "output", "Ausgang-2_ä");
    rename_joint(&mut s, "D", "D-1");
    s.simulation.cycles = 0.05;
    let run = simulate(&Model::new(&s).unwrap(), &mut |_| {}).unwrap();
    let names: Vec<&str> = run.series.columns().iter().map(|c| c.name).collect();
    for n in ["theta_Ausgang-2_ä", "D-1_force_x", "D-1_x"] {
        assert!(names.contains(&n), "{n} not in {names:?}");
    }
    let mut sorted = names.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted.len(), names.len());
}
