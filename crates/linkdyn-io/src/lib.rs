//! File formats of linkdyn: scenario files (TOML, with `--set` overrides) and result
//! files (`timeseries.csv`, `summary.json`).
//!
//! Scenario loading starts from the built-in paper baseline
//! ([`linkdyn::scenario::Scenario::default`]), merges the keys of the file over it, then
//! the `--set KEY=VALUE` overrides, and deserialises the result. Every key is checked
//! against the scenario reference ([`linkdyn::scenario::fields`]): an unknown key is an
//! error that lists the close matches; a value of the wrong type is an error that names
//! the key path.

mod results;
mod scenario_file;
mod table;

pub use results::{
    prepare_output_dir, read_columns_csv, read_summary_scenario, write_run, write_summary_json,
    write_timeseries_csv, SummaryFile,
};
pub use scenario_file::{
    commented_baseline, commented_template, explain_failure, extreme_values, load_scenario,
    parse_scenario, parse_set, reference_markdown, scenario_keys, template_keys, toml_literal,
    IoError, KeyDoc, EXTREME_LARGE, EXTREME_SMALL,
};
pub use table::{read_table_parquet, write_table_csv, write_table_parquet, Cells, Column, Table};
