//! Python values to scenario values (TOML), and scenarios given as Python objects to the
//! text, origin and overrides that the CLI's loader takes.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyList, PyString, PyTuple};
use toml::Value;

/// A Python value as a TOML value: `bool`, `int` (or anything with `__index__`), `float`
/// (or anything with `__float__`), `str`, `list`/`tuple` of those, `dict` with string
/// keys, and numpy scalars and arrays (through `tolist`). `key` names the value in the
/// error. A value nested deeper than [`MAX_DEPTH`] (or one that contains itself) is an
/// error naming where, not a stack overflow.
pub fn to_toml(key: &str, obj: &Bound<'_, PyAny>) -> Result<Value, String> {
    to_toml_at(key, obj, 0)
}

/// The deepest nesting of lists and dicts a scenario value may have: the deepest
/// scenario key (a custom mechanism's body field in an array of tables) is 4 levels.
pub const MAX_DEPTH: usize = 32;

fn to_toml_at(key: &str, obj: &Bound<'_, PyAny>, depth: usize) -> Result<Value, String> {
    if depth > MAX_DEPTH {
        return Err(format!(
            "{key}: nested more than {MAX_DEPTH} levels deep (a list or dict that contains itself?); a scenario value is at most a few levels deep"
        ));
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(
            obj.extract().map_err(|e| format!("{key}: {e}"))?,
        ));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_string()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| format!("{key}: a table's keys must be strings, not {k}"))?;
            let inner = format!("{key}.{k}");
            table.insert(k, to_toml_at(&inner, &v, depth + 1)?);
        }
        return Ok(Value::Table(table));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = obj
            .try_iter()
            .map_err(|e| format!("{key}: {e}"))?
            .enumerate()
            .map(|(i, item)| {
                item.map_err(|e| format!("{key}: {e}"))
                    .and_then(|item| to_toml_at(&format!("{key}[{i}]"), &item, depth + 1))
            })
            .collect::<Result<Vec<_>, _>>()?;
        return Ok(Value::Array(items));
    }
    // numpy arrays and scalars: as the Python lists and numbers they hold.
    if obj.hasattr("tolist").unwrap_or(false) {
        if let Ok(plain) = obj.call_method0("tolist") {
            return to_toml_at(key, &plain, depth + 1);
        }
    }
    if obj.hasattr("__index__").unwrap_or(false) {
        return obj
            .extract::<i64>()
            .map(Value::Integer)
            .map_err(|_| format!("{key}: the integer {obj} does not fit 64 bits"));
    }
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(Value::Float(x));
    }
    let type_name = obj
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    Err(format!(
        "{key}: a value of type {type_name} cannot be a scenario value (expected a float, int, \
         str, bool, list or dict)"
    ))
}

/// Insert `value` at the dotted `path` of `table`, creating the tables on the way; a
/// table value is merged key by key, so that nested and dotted keys can be mixed.
fn insert(table: &mut toml::Table, path: &str, value: Value) {
    let (head, rest) = match path.split_once('.') {
        Some((head, rest)) => (head, Some(rest)),
        None => (path, None),
    };
    match (rest, value) {
        (Some(rest), value) => {
            let entry = table
                .entry(head.to_string())
                .or_insert_with(|| Value::Table(toml::Table::new()));
            if !entry.is_table() {
                *entry = Value::Table(toml::Table::new());
            }
            if let Value::Table(inner) = entry {
                insert(inner, rest, value);
            }
        }
        (None, Value::Table(items)) => {
            for (k, v) in items {
                let entry = table
                    .entry(head.to_string())
                    .or_insert_with(|| Value::Table(toml::Table::new()));
                if !entry.is_table() {
                    *entry = Value::Table(toml::Table::new());
                }
                if let Value::Table(inner) = entry {
                    insert(inner, &k, v);
                }
            }
        }
        (None, value) => {
            table.insert(head.to_string(), value);
        }
    }
}

/// A dict of scenario keys (nested tables, dotted keys, or both) as TOML text.
pub fn dict_to_toml_text(dict: &Bound<'_, PyDict>) -> Result<String, String> {
    let mut table = toml::Table::new();
    for (k, v) in dict.iter() {
        let key: String = k
            .extract()
            .map_err(|_| format!("scenario keys must be strings, not {k}"))?;
        insert(&mut table, &key, to_toml(&key, &v)?);
    }
    toml::to_string(&table).map_err(|e| format!("the scenario dict cannot be written as TOML: {e}"))
}

/// `KEY=VALUE` overrides (the CLI's `--set`) from a dict of key paths; a dict value
/// stands for the keys below its key.
pub fn overrides(dict: &Bound<'_, PyDict>) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    for (k, v) in dict.iter() {
        let key: String = k
            .extract()
            .map_err(|_| format!("set: keys must be strings, not {k}"))?;
        push_leaves(&key, to_toml(&key, &v)?, &mut out);
    }
    Ok(out)
}

fn push_leaves(key: &str, value: Value, out: &mut Vec<String>) {
    match value {
        Value::Table(items) => {
            for (k, v) in items {
                push_leaves(&format!("{key}.{k}"), v, out);
            }
        }
        value => out.push(format!("{key}={}", linkdyn_io::toml_literal(&value))),
    }
}
