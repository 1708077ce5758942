//! Scenario files: load, merge, override, and print the commented baseline.

use linkdyn::scenario::{fields, FieldDoc, MechanismType, Scenario};
use std::fmt;
use std::path::Path;
use toml::{Table, Value};

/// A scenario that cannot be read.
#[derive(Debug)]
pub enum IoError {
    /// The file could not be read or written.
    File { path: String, message: String },
    /// The file is not valid TOML.
    Syntax { path: String, message: String },
    /// A key that the scenario does not have.
    UnknownKey {
        key: String,
        origin: String,
        close: Vec<String>,
    },
    /// A `--set` argument that is not `KEY=VALUE` with a TOML value.
    BadSet { argument: String, message: String },
    /// A value of the wrong type or an unknown word.
    BadValue { key: String, message: String },
    /// A key of another mechanism than the scenario's `mechanism.type`.
    ForeignKey {
        key: String,
        origin: String,
        mechanism: &'static str,
        bodies: String,
    },
}

impl fmt::Display for IoError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IoError::File { path, message } => write!(f, "{path}: {message}"),
            IoError::Syntax { path, message } => write!(f, "{path}: invalid TOML: {message}"),
            IoError::UnknownKey { key, origin, close } => {
                write!(f, "unknown key `{key}` ({origin})")?;
                if close.is_empty() {
                    write!(f, "; run `linkdyn scenario` for the list of keys")
                } else {
                    write!(
                        f,
                        "; did you mean {}?",
                        close
                            .iter()
                            .map(|c| format!("`{c}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                }
            }
            IoError::BadSet { argument, message } => write!(f, "--set {argument}: {message}"),
            IoError::BadValue { key, message } => write!(f, "{key}: {message}"),
            IoError::ForeignKey {
                key,
                origin,
                mechanism,
                bodies,
            } => write!(
                f,
                "`{key}` ({origin}) is not a key of the {mechanism} (its bodies: {bodies}); set mechanism.type for another mechanism"
            ),
        }
    }
}

impl std::error::Error for IoError {}

/// The baseline as a TOML table.
#[cfg(test)]
fn baseline_table() -> Table {
    template_table(MechanismType::FourBar)
}

/// A mechanism's template as a TOML table.
fn template_table(kind: MechanismType) -> Table {
    match Value::try_from(Scenario::template(kind)) {
        Ok(Value::Table(t)) => t,
        _ => unreachable!("a template scenario serialises to a table"),
    }
}

/// Whether `key` belongs to a mechanism other than `kind` only
/// ([`MechanismType::has_key`]).
fn foreign(key: &str, kind: MechanismType) -> bool {
    !kind.has_key(key)
}

/// The mechanism a file and its overrides ask for (`mechanism.type`, the last one set).
fn mechanism_type(
    user: &[(String, Value)],
    sets: &[(String, Value, String)],
) -> Result<MechanismType, IoError> {
    let chosen = sets
        .iter()
        .rev()
        .map(|(k, v, _)| (k, v))
        .chain(user.iter().rev().map(|(k, v)| (k, v)))
        .find(|(k, _)| k.as_str() == "mechanism.type");
    match chosen {
        None => Ok(MechanismType::FourBar),
        Some((_, value)) => {
            value
                .clone()
                .try_into()
                .map_err(|e: toml::de::Error| IoError::BadValue {
                    key: "mechanism.type".into(),
                    message: e.message().to_string(),
                })
        }
    }
}

/// Keys of the schema closest to `key` (Jaro–Winkler similarity ≥ 0.8, best first).
fn close_matches(key: &str, docs: &[FieldDoc]) -> Vec<String> {
    let mut scored: Vec<(f64, &str)> = docs
        .iter()
        .map(|d| (strsim::jaro_winkler(key, &d.key), d.key.as_str()))
        .filter(|(s, _)| *s >= 0.8)
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    scored
        .into_iter()
        .take(3)
        .map(|(_, k)| k.to_string())
        .collect()
}

/// Whether `key` is the documented key `doc`, where a `<…>` segment of `doc` stands for
/// any one segment (a body's or a joint's name: `initial.modal.<body>.rates`).
fn key_matches(doc: &str, key: &str) -> bool {
    let (mut d, mut k) = (doc.split('.'), key.split('.'));
    loop {
        match (d.next(), k.next()) {
            (None, None) => return true,
            (Some(pattern), Some(part))
                if pattern.starts_with('<') && pattern.ends_with('>') && !part.is_empty() => {}
            (Some(a), Some(b)) if a == b => {}
            _ => return false,
        }
    }
}

fn check_key(key: &str, origin: &str, docs: &[FieldDoc]) -> Result<(), IoError> {
    if docs.iter().any(|d| key_matches(&d.key, key)) {
        Ok(())
    } else {
        Err(IoError::UnknownKey {
            key: key.to_string(),
            origin: origin.to_string(),
            close: close_matches(key, docs),
        })
    }
}

/// The tables of a list of them (`[[bodies]]`, `[[joints]]`) keyed as `--set` names
/// them: `bodies.<name>.<key>` for each top-level key of each table (an unnamed one by
/// its index), for the key check.
fn table_list_keys(key: &str, value: &Value) -> Vec<String> {
    let Value::Array(items) = value else {
        return Vec::new();
    };
    let mut keys = Vec::new();
    for (i, item) in items.iter().enumerate() {
        if let Value::Table(t) = item {
            let name = match t.get("name") {
                Some(Value::String(n)) if !n.is_empty() && !n.contains('.') => n.clone(),
                _ => i.to_string(),
            };
            keys.extend(t.keys().map(|k| format!("{key}.{name}.{k}")));
        }
    }
    keys
}

/// Every leaf key path of a table, with its value.
fn leaves(prefix: &str, table: &Table, out: &mut Vec<(String, Value)>) {
    for (k, v) in table {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Table(t) => leaves(&path, t, out),
            other => out.push((path, other.clone())),
        }
    }
}

/// Set `path` (dotted) in `table`, creating intermediate tables. A path into a list of
/// tables (`bodies.<name>.<key>`) sets the key in the table of that name.
fn insert(table: &mut Table, path: &str, value: Value) -> Result<(), String> {
    if let Some((list, rest)) = path.split_once('.') {
        if let Some(Value::Array(items)) = table.get_mut(list) {
            let (name, key) = rest.split_once('.').unwrap_or((rest, ""));
            let names: Vec<String> = items
                .iter()
                .filter_map(|t| t.get("name").and_then(Value::as_str).map(str::to_string))
                .collect();
            let item = items
                .iter_mut()
                .find(|t| t.get("name").and_then(Value::as_str) == Some(name))
                .and_then(Value::as_table_mut);
            return match (item, key.is_empty()) {
                (Some(t), false) => {
                    insert_path(t, key, value);
                    Ok(())
                }
                (_, true) => Err(format!(
                    "{list}.{name} is a table of [[{list}]]: set one of its keys, {list}.{name}.<key>"
                )),
                (None, false) => Err(format!(
                    "no table of [[{list}]] is named {name:?} (the names: {})",
                    names.join(", ")
                )),
            };
        }
    }
    insert_path(table, path, value);
    Ok(())
}

/// A `[clearances.<joint>]` table starts as the template's `[joint]` without `at`, so
/// that each key a file leaves out takes the template's default.
fn seed_clearance(table: &mut Table, key: &str, template_joint: Option<&Value>) {
    let mut parts = key.split('.');
    let (Some("clearances"), Some(name)) = (parts.next(), parts.next()) else {
        return;
    };
    let Some(Value::Table(joint)) = template_joint else {
        return;
    };
    let clearances = table
        .entry("clearances")
        .or_insert_with(|| Value::Table(Table::new()));
    if let Value::Table(clearances) = clearances {
        if !clearances.contains_key(name) {
            let mut seeded = joint.clone();
            seeded.remove("at");
            clearances.insert(name.to_string(), Value::Table(seeded));
        }
    }
}

/// Set `path` (dotted) in `table`, creating intermediate tables.
fn insert_path(table: &mut Table, path: &str, value: Value) {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts.pop().unwrap_or(path);
    let mut t = table;
    for p in parts {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        if !entry.is_table() {
            *entry = Value::Table(Table::new());
        }
        t = entry.as_table_mut().expect("just made a table");
    }
    t.insert(last.to_string(), value);
}

/// Longest `--set` key accepted (the longest scenario key has 36 characters).
const MAX_KEY_CHARS: usize = 100;

/// Parse one `KEY=VALUE` override: the key path and a TOML value. A bare word
/// (letters, digits, `-`, `_`) that is not valid TOML is taken as a string, so that
/// `--set drive.mode=constant-speed` works without shell quoting.
pub fn parse_set(argument: &str) -> Result<(String, Value), IoError> {
    let bad = |message: &str| IoError::BadSet {
        argument: crate::shown::quoted(argument),
        message: message.to_string(),
    };
    if argument.contains(['\n', '\r']) {
        return Err(bad(
            "the argument holds a line break; give one KEY=VALUE per --set (a value is one line of TOML)",
        ));
    }
    let (key, value) = argument
        .split_once('=')
        .ok_or_else(|| bad("expected KEY=VALUE, e.g. links.coupler.flexural_rigidity=2.37e3"))?;
    let key = key.trim();
    let value = value.trim();
    if key.is_empty() {
        return Err(bad("the key is empty"));
    }
    if key.chars().count() > MAX_KEY_CHARS {
        // Neither echo nor compare a huge key: quote its start only.
        let start: String = key.chars().take(40).collect();
        return Err(IoError::BadSet {
            argument: format!("{start}…"),
            message: format!(
                "the key is {} characters long; no scenario key has more than {MAX_KEY_CHARS}",
                key.chars().count()
            ),
        });
    }
    // A number that f64 cannot hold: Rust parses it to ±inf or 0, TOML rejects it or
    // rounds it to 0; neither is silently accepted.
    if let Ok(v) = value.parse::<f64>() {
        let literal = value.to_ascii_lowercase();
        let named = literal.contains("inf") || literal.contains("nan");
        let digits = literal
            .split(['e', 'E'])
            .next()
            .is_some_and(|m| m.chars().any(|c| ('1'..='9').contains(&c)));
        if !named && (!v.is_finite() || (v == 0.0 && digits)) {
            return Err(bad(&format!(
                "{value} is outside the range of 64-bit floating point (about 2.2e-308 to 1.8e308 in magnitude)"
            )));
        }
    }
    match toml::from_str::<Table>(&format!("v = {value}")) {
        Ok(mut t) if t.len() == 1 => Ok((key.to_string(), t.remove("v").expect("parsed key v"))),
        Ok(_) => Err(bad("the value is more than one TOML value")),
        Err(e) => {
            let word = !value.is_empty()
                && value
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
            if word {
                Ok((key.to_string(), Value::String(value.to_string())))
            } else {
                Err(bad(&format!("the value is not TOML: {}", e.message())))
            }
        }
    }
}

/// Load a scenario: the baseline, merged with the file (if any), then the overrides.
pub fn load_scenario(path: Option<&Path>, sets: &[String]) -> Result<Scenario, IoError> {
    match path {
        Some(path) => {
            let shown = path.display().to_string();
            let text = std::fs::read_to_string(path).map_err(|e| IoError::File {
                path: shown.clone(),
                message: e.to_string(),
            })?;
            parse_scenario(&text, &shown, sets)
        }
        None => parse_scenario("", "", sets),
    }
}

/// A scenario from the TOML `text` of a file named `origin` (for messages), merged over
/// the baseline, then the overrides `sets`.
pub fn parse_scenario(text: &str, origin: &str, sets: &[String]) -> Result<Scenario, IoError> {
    let docs = fields();
    let user: Table = toml::from_str(text).map_err(|e| IoError::Syntax {
        path: origin.to_string(),
        message: e.to_string(),
    })?;
    let mut user_leaves = Vec::new();
    leaves("", &user, &mut user_leaves);
    let mut set_leaves = Vec::new();
    for argument in sets {
        let (key, value) = parse_set(argument)?;
        let from = format!("in --set {}", crate::shown::quoted(argument));
        match value {
            // An inline table stands for the keys below its key, as in a file.
            Value::Table(t) => {
                let mut inner = Vec::new();
                leaves(&key, &t, &mut inner);
                set_leaves.extend(inner.into_iter().map(|(k, v)| (k, v, from.clone())));
            }
            value => set_leaves.push((key, value, from)),
        }
    }
    let file_origin = format!("in {origin}");
    for (key, value) in &user_leaves {
        check_key(key, &file_origin, &docs)?;
        for inner in table_list_keys(key, value) {
            check_key(&inner, &file_origin, &docs)?;
        }
    }
    for (key, value, from) in &set_leaves {
        check_key(key, from, &docs)?;
        for inner in table_list_keys(key, value) {
            check_key(&inner, from, &docs)?;
        }
    }
    let kind = mechanism_type(&user_leaves, &set_leaves)?;
    let mut table = template_table(kind);
    let template_joint = table.get("joint").cloned();
    let all = user_leaves
        .into_iter()
        .map(|(k, v)| (k, v, file_origin.clone()))
        .chain(set_leaves);
    for (key, value, from) in all {
        if foreign(&key, kind) {
            return Err(IoError::ForeignKey {
                key,
                origin: from,
                mechanism: kind.noun(),
                bodies: kind.bodies().join(", "),
            });
        }
        seed_clearance(&mut table, &key, template_joint.as_ref());
        insert(&mut table, &key, value).map_err(|message| IoError::BadValue {
            key: key.clone(),
            message: format!("{message} ({from})"),
        })?;
    }
    let value = Value::Table(table);
    let mut scenario: Scenario = serde_path_to_error::deserialize(value.clone()).map_err(|e| {
        let key = e.path().to_string();
        let message = e.inner().to_string();
        // serde's words for a number or a table where a word is expected ("invalid type:
        // unit variant, expected string only") name no value: say what was given and
        // what the key takes.
        let message = if message.starts_with("invalid type: unit variant") {
            let given = key
                .split('.')
                .try_fold(&value, |v, k| v.get(k))
                .map_or_else(|| "this value".to_string(), toml_value);
            let words = docs
                .iter()
                .find(|d| d.key == key)
                .map_or("a word", |d| d.unit);
            format!("{given} is not one of the words {words} (give it as a string)")
        } else {
            message
        };
        IoError::BadValue { key, message }
    })?;
    crate::wear_profile::read_profiles(&mut scenario, Path::new(origin).parent())?;
    Ok(scenario)
}

/// Format a TOML value as it appears on the right of `=`.
fn toml_value(v: &Value) -> String {
    match v {
        // TOML spells the not-a-number `nan` (Rust's `{:?}` gives `NaN`).
        Value::Float(f) if f.is_nan() => "nan".into(),
        Value::Float(f) => {
            let s = format!("{f:?}");
            if s.contains('e') || s.contains('.') || s.contains("inf") || s.contains("nan") {
                s
            } else {
                format!("{s}.0")
            }
        }
        Value::Array(items) => {
            let items: Vec<String> = items.iter().map(toml_value).collect();
            format!("[{}]", items.join(", "))
        }
        other => other.to_string(),
    }
}

/// The baseline scenario as TOML, every key preceded by a comment with its meaning,
/// unit and paper symbol. Parsing it back gives [`Scenario::default`].
pub fn commented_baseline() -> String {
    commented_template(MechanismType::FourBar)
}

/// A mechanism's template as a commented TOML file (its own keys only). Parsing it back
/// gives [`Scenario::template`].
pub fn commented_template(kind: MechanismType) -> String {
    let mut out = match kind {
        MechanismType::FourBar => String::from(
            "# linkdyn scenario: the source paper's baseline (Rzine et al.).\n\
             # Every key is optional in a file; missing keys keep these values.\n",
        ),
        MechanismType::SliderCrank => String::from(
            "# linkdyn scenario: the slider-crank template (the clearance benchmark of Flores\n\
             # and Ambrosio, ideal joint, rigid bodies). Every key but mechanism.type is\n\
             # optional in a file; missing keys keep these values.\n",
        ),
        MechanismType::Custom => String::from(
            "# linkdyn scenario: a custom mechanism, here the template's Watt six-bar (the\n\
             # paper's four-bar whose ternary rocker drives a second dyad; rigid bodies, ideal\n\
             # joints). Every key but mechanism.type is optional in a file; a file's [[bodies]]\n\
             # and [[joints]] replace the template's lists whole.\n",
        ),
    };
    let mut section = String::new();
    let mut lists = Vec::new();
    for KeyDoc {
        field: doc,
        default,
    } in template_keys(kind)
    {
        if foreign(&doc.key, kind) {
            continue;
        }
        if ["bodies", "joints"].contains(&doc.key.split('.').next().unwrap_or_default()) {
            // The lists of tables go last, as [[bodies]] and [[joints]] blocks.
            lists.push((doc, default));
            continue;
        }
        if doc.key == "clearances" {
            // The head of the per-joint tables: a pattern, shown as a comment above them.
            out.push_str(&format!("\n# {} [{}]\n", doc.doc, doc.unit));
            continue;
        }
        let (table, name) = doc.key.rsplit_once('.').unwrap_or(("", doc.key.as_str()));
        if table != section {
            // A table per body (`initial.modal.<body>`) is shown commented: it is a
            // pattern, not a table of the template.
            let pattern = if table.contains('<') { "# " } else { "" };
            out.push_str(&format!("\n{pattern}[{table}]\n"));
            section = table.to_string();
        }
        out.push_str(&format!(
            "# {} [{}; symbol {}]\n",
            doc.doc, doc.unit, doc.symbol
        ));
        match default {
            Some(v) if table.contains('<') => {
                out.push_str(&format!("# {name} = {}\n", toml_value(&v)))
            }
            Some(v) => out.push_str(&format!("{name} = {}\n", toml_value(&v))),
            None => out.push_str(&format!("# {name} = (not set)\n")),
        }
    }
    out.push_str(&table_lists(&lists));
    out
}

/// The `[[bodies]]` and `[[joints]]` blocks of a template, each list's keys documented
/// before its first table.
fn table_lists(lists: &[(FieldDoc, Option<Value>)]) -> String {
    let mut out = String::new();
    for list in ["bodies", "joints"] {
        let Some((head, Some(Value::Array(items)))) = lists.iter().find(|(d, _)| d.key == list)
        else {
            continue;
        };
        out.push_str(&format!("\n# {} [{}]\n", head.doc, head.unit));
        let prefix = format!("{list}.<");
        for (doc, _) in lists.iter().filter(|(d, _)| d.key.starts_with(&prefix)) {
            let field = doc.key.rsplit('.').next().unwrap_or_default();
            out.push_str(&format!(
                "#   {field}: {} [{}; symbol {}]\n",
                doc.doc, doc.unit, doc.symbol
            ));
        }
        // The keys in the order of the documentation (name and type first).
        let order: Vec<&str> = lists
            .iter()
            .filter(|(d, _)| d.key.starts_with(&prefix))
            .filter_map(|(d, _)| d.key.rsplit('.').next())
            .collect();
        for item in items {
            out.push_str(&format!("[[{list}]]\n"));
            if let Value::Table(t) = item {
                let mut keys: Vec<&String> = t.keys().collect();
                keys.sort_by_key(|k| order.iter().position(|o| o == k).unwrap_or(usize::MAX));
                for k in keys {
                    out.push_str(&format!("{k} = {}\n", toml_value(&t[k])));
                }
            }
            out.push('\n');
        }
    }
    out
}

/// One documented scenario key, with its baseline value.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyDoc {
    /// The key's documentation: path, unit, symbol, meaning and rule.
    pub field: FieldDoc,
    /// The baseline's value (none for an optional key the baseline leaves unset).
    pub default: Option<Value>,
}

/// Every scenario key in file order, with its baseline value: the one list that
/// `linkdyn scenario`, `docs/scenario.md` and the bindings show.
pub fn scenario_keys() -> Vec<KeyDoc> {
    template_keys(MechanismType::FourBar)
}

/// Every documented key with its value in a mechanism's template.
pub fn template_keys(kind: MechanismType) -> Vec<KeyDoc> {
    let mut base_leaves = Vec::new();
    leaves("", &template_table(kind), &mut base_leaves);
    fields()
        .into_iter()
        .map(|field| {
            // A `[clearances.<joint>]` key defaults to the template's `joint.*` value.
            let key = field.key.replacen("clearances.<joint>.", "joint.", 1);
            KeyDoc {
                default: base_leaves
                    .iter()
                    .find(|(k, _)| *k == key)
                    .map(|(_, v)| v.clone()),
                field,
            }
        })
        .collect()
}

/// A TOML value as written on the right of `=` (floats keep a decimal point).
pub fn toml_literal(value: &Value) -> String {
    toml_value(value)
}

/// The scenario reference as a Markdown table (what `docs/scenario.md` holds).
pub fn reference_markdown() -> String {
    let mut out = String::from(
        "# Scenario reference\n\n\
         A scenario is a TOML file; every key is optional and missing keys keep the paper \
         baseline shown here (`linkdyn scenario` prints it as a commented file). `--set KEY=VALUE` \
         overrides one key with a TOML value. Unknown keys and values of the wrong type are \
         errors. With `mechanism.type = \"slider-crank\"` the defaults are the slider-crank \
         template's (last column; `linkdyn scenario --mechanism slider-crank` prints it), and \
         a key of the other mechanism (—) is an error. With `mechanism.type = \"custom\"` the \
         mechanism is the `[[bodies]]` and `[[joints]]` tables (the `bodies.<body>.*` and \
         `joints.<joint>.*` keys, one table per body or joint; the template is a Watt six-bar, \
         `linkdyn scenario --mechanism custom` prints it; docs/mechanisms.md), and the \
         `links.*` keys, `mechanism.assembly` and the other mechanisms' keys are errors. \
         A number must be finite; the rule in brackets in its meaning (`> 0`, `0 < c_e ≤ 1`, \
         `within ±1e6 rad`) is the one the model checks, taken from the same schema \
         (`linkdyn::schema`), and a value outside it is an error that names the key, the \
         value and the rule; rules that involve other keys are said in words. \
         Generated by \
         `linkdyn scenario --markdown`.\n\n\
         <!-- not measured: the keys' inputs and defaults -->\n\
         | key | unit | symbol | default | slider-crank | meaning |\n|---|---|---|---|---|---|\n",
    );
    let slider_crank = template_keys(MechanismType::SliderCrank);
    let shown = |default: Option<Value>| {
        default
            .map(|v| format!("`{}`", toml_value(&v)))
            .unwrap_or_else(|| "not set".to_string())
    };
    for (
        KeyDoc {
            field: doc,
            default,
        },
        other,
    ) in scenario_keys().into_iter().zip(slider_crank)
    {
        let four_bar = if foreign(&doc.key, MechanismType::FourBar) {
            "—".to_string()
        } else {
            shown(default)
        };
        let slider = if foreign(&doc.key, MechanismType::SliderCrank) {
            "—".to_string()
        } else if doc.key == "mechanism.type" {
            "`\"slider-crank\"`".to_string()
        } else {
            shown(other.default)
        };
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} |\n",
            doc.key,
            doc.unit.replace('|', "\\|"),
            doc.symbol,
            four_bar,
            slider,
            doc.doc
        ));
    }
    out
}

/// Magnitudes outside `[EXTREME_SMALL, EXTREME_LARGE]` (other than 0) that
/// [`extreme_values`] lists: no quantity of a planar mechanism in SI units is near them.
pub const EXTREME_LARGE: f64 = 1e30;
/// See [`EXTREME_LARGE`].
pub const EXTREME_SMALL: f64 = 1e-30;

/// The scenario's numbers of extreme scale (`|v| > 1e30` or `0 < |v| < 1e-30`), as
/// `key = value`, in file order: where a solver failure that names only a time most
/// likely comes from.
pub fn extreme_values(scenario: &Scenario) -> Vec<String> {
    let Ok(Value::Table(table)) = Value::try_from(scenario) else {
        return Vec::new();
    };
    let mut all = Vec::new();
    leaves("", &table, &mut all);
    let extreme = |v: &Value| match v {
        Value::Float(f) => *f != 0.0 && !(EXTREME_SMALL..=EXTREME_LARGE).contains(&f.abs()),
        Value::Integer(i) => (*i as f64).abs() > EXTREME_LARGE,
        _ => false,
    };
    let mut out = Vec::new();
    for (key, value) in all {
        let hit = match &value {
            Value::Array(rows) => rows.iter().any(|r| match r {
                Value::Array(pair) => pair.iter().any(extreme),
                other => extreme(other),
            }),
            other => extreme(other),
        };
        if hit {
            out.push(format!("{key} = {}", toml_value(&value)));
        }
    }
    out
}

/// A simulation error with, when it names only a time (an integrator failure or a
/// non-finite output), the scenario's values of extreme scale that most likely caused it.
pub fn explain_failure(
    error: &linkdyn::simulation::SimulationError,
    scenario: &Scenario,
) -> String {
    use linkdyn::simulation::SimulationError as E;
    let message = error.to_string();
    if !matches!(error, E::Solver(_) | E::NonFinite { .. }) {
        return message;
    }
    let extreme = extreme_values(scenario);
    if extreme.is_empty() {
        return message;
    }
    format!(
        "{message}\n  the scenario has values of extreme scale (beyond 1e30 or below 1e-30 in magnitude), the likely cause: {}",
        extreme.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Numbers that f64 cannot hold are errors naming the argument (not a type error of the
    /// bare-word fallback, not a silent 0); named infinities reach validation, whose rule
    /// names the key.
    #[test]
    fn unrepresentable_numbers_are_errors() {
        for value in ["1e400", "-1e400", "1e-400", "-2.5e-999"] {
            let e = parse_set(&format!("drive.speed={value}"))
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("drive.speed")
                    && e.contains("outside the range of 64-bit floating point"),
                "{value}: {e}"
            );
        }
        for value in ["0", "0e5", "1e300", "5e-324", "inf", "nan"] {
            assert!(
                parse_set(&format!("drive.speed={value}")).is_ok(),
                "{value}"
            );
        }
    }

    /// A huge key is refused at once, quoting only its start.
    #[test]
    fn a_huge_key_is_refused_without_echoing_it() {
        let key = "k".repeat(10_000_000);
        let e = parse_set(&format!("{key}=1")).unwrap_err().to_string();
        assert!(
            e.len() < 200 && e.contains("10000000 characters"),
            "{}",
            &e[..e.len().min(200)]
        );
        let longest = fields()
            .iter()
            .map(|f| f.key.chars().count())
            .max()
            .unwrap();
        assert!(longest <= MAX_KEY_CHARS, "{longest}");
    }

    /// A malformed voltage table says what a voltage must be, at its key.
    #[test]
    fn a_bad_voltage_table_says_what_is_expected() {
        let e = load_scenario(None, &["drive.voltage=[[0,24],[1]]".to_string()])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("drive.voltage") && e.contains("a table of [t, V] pairs of numbers"),
            "{e}"
        );
        assert!(load_scenario(None, &["drive.voltage=[[0,24],[1,12]]".to_string()]).is_ok());
    }

    #[test]
    fn docs_scenario_reference_is_up_to_date() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/scenario.md");
        let on_disk = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            on_disk == reference_markdown(),
            "docs/scenario.md is stale: run `cargo run -- scenario --markdown > docs/scenario.md`"
        );
    }

    #[test]
    fn commented_baseline_parses_back_to_the_default() {
        let text = commented_baseline();
        let s: Scenario = toml::from_str(&text).unwrap();
        assert_eq!(s, Scenario::default());
    }

    #[test]
    fn every_serialised_key_is_documented_and_every_documented_key_exists() {
        let mut base = Vec::new();
        leaves("", &baseline_table(), &mut base);
        let docs = fields();
        for (k, _) in &base {
            assert!(docs.iter().any(|d| &d.key == k), "undocumented key {k}");
        }
        for d in docs.iter().filter(|d| !d.optional) {
            assert!(
                base.iter().any(|(k, _)| k == &d.key),
                "documented key {} missing",
                d.key
            );
        }
    }

    #[test]
    fn set_overrides_the_baseline() {
        let s = load_scenario(
            None,
            &[
                "links.coupler.flexural_rigidity=2.37e3".into(),
                "drive.speed=20".into(),
                "initial.deflection=undeformed".into(),
            ],
        )
        .unwrap();
        assert_eq!(s.links.coupler.flexural_rigidity, 2.37e3);
        assert_eq!(s.links.crank.flexural_rigidity, 47.4e3);
        assert_eq!(s.drive.speed, 20.0);
        assert_eq!(
            s.initial.deflection,
            linkdyn::scenario::InitialDeflection::Undeformed
        );
    }

    #[test]
    fn unknown_set_key_lists_close_matches() {
        let e = load_scenario(None, &["links.coupler.lenght=0.3".into()]).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("unknown key `links.coupler.lenght`"), "{msg}");
        assert!(msg.contains("`links.coupler.length`"), "{msg}");
    }

    #[test]
    fn wrong_type_names_the_key_path() {
        let e = load_scenario(None, &["links.rocker.mass=\"heavy\"".into()]).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("links.rocker.mass:"), "{msg}");
        assert!(msg.contains("expected f64"), "{msg}");
    }

    #[test]
    fn unknown_word_names_the_key_and_the_choices() {
        let e = load_scenario(None, &["mechanism.assembly=\"sideways\"".into()]).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("mechanism.assembly:"), "{msg}");
        assert!(msg.contains("open") && msg.contains("crossed"), "{msg}");
    }

    #[test]
    fn file_keys_are_checked_and_merged() {
        let dir = std::env::temp_dir().join(format!("linkdyn-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("good.toml");
        std::fs::write(
            &good,
            "[links.coupler]\nmodes = 5\n[simulation]\nduration = 0.5\n",
        )
        .unwrap();
        let s = load_scenario(Some(&good), &[]).unwrap();
        assert_eq!(s.links.coupler.modes, 5);
        assert_eq!(s.links.coupler.length, 0.295);
        assert_eq!(s.simulation.duration, Some(0.5));
        let bad = dir.join("bad.toml");
        std::fs::write(&bad, "[motor]\nresistence = 1.0\n").unwrap();
        let msg = load_scenario(Some(&bad), &[]).unwrap_err().to_string();
        assert!(msg.contains("`motor.resistance`"), "{msg}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn malformed_set_is_an_error() {
        assert!(parse_set("drive.speed").is_err());
        assert!(parse_set("drive.speed=[1,").is_err());
    }

    /// A solver failure that names only a time gets the scenario's values of extreme
    /// scale appended: a 1e300 V supply fails at t ≈ 1e-102 s on a non-finite
    /// derivative, and the message now names `drive.voltage`. Values of ordinary scale,
    /// including the baseline's, are not listed.
    #[test]
    fn a_failure_names_the_values_of_extreme_scale() {
        let s = load_scenario(
            None,
            &[
                "drive.mode=\"voltage\"".into(),
                "drive.voltage=1e300".into(),
            ],
        )
        .unwrap();
        assert_eq!(extreme_values(&s), ["drive.voltage = 1e300"]);
        let model = linkdyn::model::Model::new(&s).unwrap();
        let e = linkdyn::simulation::simulate(&model, &mut |_| {}).unwrap_err();
        let msg = explain_failure(&e, &s);
        assert!(
            msg.starts_with(&e.to_string()) && msg.contains("drive.voltage = 1e300"),
            "{msg}"
        );
        assert!(extreme_values(&Scenario::default()).is_empty());
        let s = load_scenario(None, &["drive.voltage=[[0, 0], [1, 1e-40]]".into()]).unwrap();
        assert_eq!(
            extreme_values(&s),
            ["drive.voltage = [[0.0, 0.0], [1.0, 1e-40]]"]
        );
    }
}
