//! docs/wear.md's table of the `wear.csv` columns is the one the code writes
//! (`folder::columns`): regenerate it with `LINKDYN_BLESS=1 cargo test -p linkdyn-wear
//! --test docs`.

use linkdyn_wear::{folder, WornJoint};

const BEGIN: &str =
    "<!-- generated: wear_columns (LINKDYN_BLESS=1 cargo test -p linkdyn-wear --test docs) -->\n";
const END: &str = "<!-- end generated -->";

fn table() -> String {
    let a = WornJoint {
        name: "A".into(),
        site: 0,
        clearance: 2e-4,
        journal_radius: 0.01,
        bins: 360,
        prefix: "joint".into(),
    };
    let c = WornJoint {
        name: "C".into(),
        site: 1,
        ..a.clone()
    };
    let first = folder::columns(std::slice::from_ref(&a));
    let both = folder::columns(&[a, c]);
    let mut out =
        String::from("| column | unit | with a second wearing joint C |\n|---|---|---|\n");
    for (name, unit) in &first {
        let also: Vec<&str> = both
            .iter()
            .filter(|(n, _)| n.starts_with("C_") && n[2..] == *name)
            .map(|(n, _)| n.as_str())
            .collect();
        out.push_str(&format!(
            "| `{name}` | {unit} | {} |\n",
            also.first()
                .map_or(String::new(), |n| format!("also `{n}`"))
        ));
    }
    out
}

#[test]
fn the_column_table_of_wear_md_is_the_code_s() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/wear.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text.find(BEGIN).expect("the table's start marker") + BEGIN.len();
    let end = text.find(END).expect("the table's end marker");
    let generated = table();
    if std::env::var_os("LINKDYN_BLESS").is_some() {
        let blessed = format!("{}{generated}{}", &text[..start], &text[end..]);
        std::fs::write(&path, blessed).unwrap();
        return;
    }
    assert_eq!(
        &text[start..end],
        generated,
        "docs/wear.md's column table is stale: bless it"
    );
}
