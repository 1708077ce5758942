//! What the command-line tests share: running `linkdyn`, and a fresh folder per test.
use std::path::PathBuf;
use std::process::{Command, Output};

/// Run the `linkdyn` that this test build made.
pub fn linkdyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_linkdyn"))
        .args(args)
        .output()
        .expect("run linkdyn")
}

/// An empty temporary folder of this process, named `prefix-name` (not yet created).
pub fn temp_dir(prefix: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("{prefix}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}
