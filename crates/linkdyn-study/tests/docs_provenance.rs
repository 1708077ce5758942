//! Numbers that cannot go stale: every number of README.md and docs/*.md that comes from a
//! run is either generated (a table between `<!-- generated: NAME (COMMAND) -->` and
//! `<!-- end generated -->`, rewritten by its command and checked by a test) or quoted with
//! the commit and the command that produced it, on a provenance line
//!
//! ```text
//! *Measured at 7a20d62 (2026-12-24) with `linkdyn run examples/x.toml`; 2 cores.*
//! ```
//!
//! (docs/README.md states the rule). What this test enforces:
//!
//! - every Markdown table (a run of lines starting with `|`) is inside generated markers,
//!   or has `<!-- not measured: WHY -->` on one of the 3 lines above its first row (inputs,
//!   defaults, definitions, an index), or has a provenance line within 4 lines above its
//!   first row or below its last;
//! - every line (outside code blocks) that starts with `*Measured at` is a well-formed
//!   provenance line (and none is indented or opens mid-line): a
//!   commit of 7 to 40 hexadecimal digits, its date in brackets, ` with ` and a command in
//!   backticks, closed by `*`; where the repository's history is at hand (not a shallow
//!   clone), the commit is an ancestor of HEAD and the date is its author date;
//! - generated markers pair up, and no page keeps the old blanket rule ("the numbers are
//!   those of the commit that last changed this page"), which a prose edit silently
//!   falsifies.
//!
//! Numbers in prose carry a provenance line after their paragraph or at the head of their
//! section; that placement is reviewed, not tested.
use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
/// How far (in lines) a provenance line may be from its table.
const REACH: usize = 4;
/// How far above a table its `<!-- not measured: … -->` marker may be.
const MARKER_REACH: usize = 3;

fn pages() -> Vec<PathBuf> {
    let mut pages = vec![Path::new(ROOT).join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    pages.extend(docs);
    pages
}

/// A provenance line's commit and date, or why the line is malformed.
fn provenance(line: &str) -> Option<Result<(String, String), String>> {
    let rest = line.trim_end().strip_prefix("*Measured at ")?;
    let parse = || -> Result<(String, String), String> {
        let (commit, rest) = rest.split_once(' ').ok_or("no date after the commit")?;
        if !(7..=40).contains(&commit.len()) || !commit.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(format!("`{commit}` is not a commit (7 to 40 hex digits)"));
        }
        let date = rest
            .strip_prefix('(')
            .and_then(|r| r.get(..11))
            .and_then(|d| d.strip_suffix(')'))
            .filter(|d| {
                d.len() == 10
                    && d.bytes().enumerate().all(|(k, b)| {
                        (k == 4 || k == 7) == (b == b'-') && (b == b'-' || b.is_ascii_digit())
                    })
            })
            .ok_or("no date (YYYY-MM-DD) in brackets after the commit")?;
        let rest = &rest[12..];
        let command = rest
            .strip_prefix(" with `")
            .ok_or("no ` with `COMMAND`` after the date")?;
        if !command.contains('`') || command.starts_with('`') {
            return Err("the command is not closed by a backtick".into());
        }
        if !rest.ends_with('*') || rest.ends_with("**") {
            return Err("the line does not end with a single `*`".into());
        }
        Ok((commit.to_string(), date.to_string()))
    };
    Some(parse())
}

/// Check one page's text; `name` for the messages. Returns the provenance lines' commits
/// and dates, and every rule broken.
fn check_page(name: &str, text: &str) -> (Vec<(String, String, String)>, Vec<String>) {
    let lines: Vec<&str> = text.lines().collect();
    let mut errors = Vec::new();
    let mut commits = Vec::new();
    let is_provenance = |k: usize| lines[k].starts_with("*Measured at ");

    for phrase in [
        "last changed this page",
        "last changed their page",
        "of this page's last change",
        "the code of this page's commit",
        "git log -1 --",
    ] {
        if text.contains(phrase) {
            errors.push(format!(
                "{name}: the blanket rule \"{phrase}\": quote the commit on a provenance line"
            ));
        }
    }

    // Generated blocks.
    let mut generated = vec![false; lines.len()];
    let mut open: Option<usize> = None;
    for (k, line) in lines.iter().enumerate() {
        if line.starts_with("<!-- generated: ") {
            if let Some(o) = open {
                errors.push(format!(
                    "{name}:{}: generated block not ended before line {}",
                    o + 1,
                    k + 1
                ));
            }
            open = Some(k);
        } else if line.starts_with("<!-- end generated -->") {
            if open.take().is_none() {
                errors.push(format!("{name}:{}: `end generated` without a block", k + 1));
            }
        } else if open.is_some() {
            generated[k] = true;
        }
    }
    if let Some(o) = open {
        errors.push(format!("{name}:{}: generated block never ended", o + 1));
    }

    // Provenance lines, outside fenced code blocks.
    let mut fenced = false;
    for (k, line) in lines.iter().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        }
        if fenced {
            continue;
        }
        match provenance(line) {
            Some(Ok((commit, date))) => commits.push((format!("{name}:{}", k + 1), commit, date)),
            Some(Err(why)) => errors.push(format!(
                "{name}:{}: malformed provenance line: {why}",
                k + 1
            )),
            None if line.contains(" *Measured at")
                || line.trim_start().starts_with("*Measured at") =>
            {
                errors.push(format!(
                    "{name}:{}: a provenance line must start the line with `*Measured at`",
                    k + 1
                ))
            }
            None => {}
        }
    }

    // Tables, outside fenced code blocks.
    let mut fenced = false;
    let mut k = 0;
    while k < lines.len() {
        if lines[k].trim_start().starts_with("```") {
            fenced = !fenced;
        }
        // A table inside a list item is indented: it counts as any other.
        let row = |line: &str| line.trim_start().starts_with('|');
        if fenced || !row(lines[k]) {
            k += 1;
            continue;
        }
        let first = k;
        while k + 1 < lines.len() && row(lines[k + 1]) {
            k += 1;
        }
        let last = k;
        k += 1;
        if generated[first] {
            continue;
        }
        let marked = (first.saturating_sub(MARKER_REACH)..first)
            .any(|j| lines[j].starts_with("<!-- not measured: "));
        let quoted = (first.saturating_sub(REACH)..first)
            .chain(last + 1..(last + 1 + REACH).min(lines.len()))
            .any(is_provenance);
        if !marked && !quoted {
            errors.push(format!(
                "{name}:{}: the table `{}` is neither generated, nor marked \
                 `<!-- not measured: WHY -->`, nor quoted by a `*Measured at COMMIT (DATE) \
                 with `COMMAND`…*` line within {REACH} lines",
                first + 1,
                lines[first].chars().take(60).collect::<String>()
            ));
        }
    }
    (commits, errors)
}

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .current_dir(ROOT)
        .args(args)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

#[test]
fn every_measured_number_of_the_docs_is_generated_or_quoted_with_its_commit() {
    let mut errors = Vec::new();
    let mut commits = Vec::new();
    for path in pages() {
        let name = path
            .strip_prefix(ROOT)
            .unwrap_or(&path)
            .display()
            .to_string();
        let (c, e) = check_page(&name, &std::fs::read_to_string(&path).unwrap());
        commits.extend(c);
        errors.extend(e);
    }
    assert!(!commits.is_empty(), "no provenance line found");
    // The commits against the history, where it is at hand.
    if git(&["rev-parse", "--is-shallow-repository"]).as_deref() == Some("false") {
        for (at, commit, date) in &commits {
            match git(&[
                "log",
                "-1",
                "--format=%ad",
                "--date=short",
                &format!("{commit}^{{commit}}"),
            ]) {
                None => errors.push(format!("{at}: commit {commit} is not in the repository")),
                Some(d) if d != *date => {
                    errors.push(format!("{at}: commit {commit} is of {d}, not {date}"))
                }
                Some(_) => {
                    if git(&["merge-base", "--is-ancestor", commit, "HEAD"]).is_none() {
                        errors.push(format!("{at}: commit {commit} is not an ancestor of HEAD"));
                    }
                }
            }
        }
    }
    assert!(errors.is_empty(), "\n{}", errors.join("\n"));
}

#[test]
fn the_rule_catches_what_it_should() {
    let ok = "*Measured at 7a20d62 (2026-12-24) with `linkdyn run x.toml`; 2 cores.*";
    assert_eq!(
        provenance(ok),
        Some(Ok(("7a20d62".to_string(), "2026-12-24".to_string())))
    );
    for bad in [
        "*Measured at 7a20 (2026-12-24) with `linkdyn run`.*",
        "*Measured at 7a20d6z (2026-12-24) with `linkdyn run`.*",
        "*Measured at 7a20d62 2026-12-24 with `linkdyn run`.*",
        "*Measured at 7a20d62 (2026-12-24) by hand.*",
        "*Measured at 7a20d62 (2026-12-24) with `linkdyn run.*",
        "*Measured at 7a20d62 (2026-12-24) with `linkdyn run`",
    ] {
        assert!(matches!(provenance(bad), Some(Err(_))), "{bad}");
    }
    let table = "| a | b |\n|---|---|\n| 1 | 2 |\n";
    assert_eq!(check_page("p", table).1.len(), 1, "a bare table");
    assert!(check_page("p", &format!("{table}\n{ok}\n")).1.is_empty());
    assert!(check_page("p", &format!("{ok}\n\n{table}")).1.is_empty());
    assert!(
        check_page("p", &format!("{ok}\n\n\n\n\n{table}")).1.len() == 1,
        "too far"
    );
    assert!(
        check_page("p", &format!("<!-- not measured: inputs -->\n{table}"))
            .1
            .is_empty()
    );
    let generated = format!("<!-- generated: t (cmd) -->\n{table}<!-- end generated -->\n");
    assert!(check_page("p", &generated).1.is_empty());
    assert_eq!(
        check_page("p", &format!("<!-- generated: t (cmd) -->\n{table}"))
            .1
            .len(),
        1
    );
    assert!(
        check_page("p", &format!("```\n{table}```\n")).1.is_empty(),
        "code block"
    );
    assert_eq!(
        check_page(
            "p",
            "the numbers of the commit that last changed this page\n"
        )
        .1
        .len(),
        1
    );
    assert_eq!(
        check_page("p", "as *Measured at 7a20d62* says\n").1.len(),
        1
    );
}
