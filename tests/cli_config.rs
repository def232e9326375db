//! The configuration on the command line: a config file's keys are read, and each flag
//! given overrides its key while the others keep the file's values.

mod common;

use common::chebrdf;
use std::path::Path;
use tempfile::TempDir;

fn config_line(args: &[&str], dir: &Path) -> String {
    let out = chebrdf()
        .arg("sim")
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "sim {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    text.lines()
        .find(|l| l.starts_with("config:"))
        .unwrap_or_else(|| panic!("no `config:` line in\n{text}"))
        .to_string()
}

#[test]
fn flags_override_the_config_file() {
    let dir = TempDir::new().unwrap();
    std::fs::write(
        dir.path().join("c.json"),
        r#"{"w_x": 12, "model": "phong", "micro": "shared", "n_max": 64}"#,
    )
    .unwrap();
    let words = |l: &str| l.split_whitespace().map(String::from).collect::<Vec<_>>();

    // The file alone is read...
    let file = words(&config_line(
        &["--config", "c.json", "--count", "20"],
        dir.path(),
    ));
    for w in ["phong", "shared", "n_max=64", "w_x=12"] {
        assert!(file.iter().any(|x| x == w), "`{w}` not in {file:?}");
    }
    // ...and each flag given overrides it; the other keys keep the file's values.
    let both = words(&config_line(
        &[
            "--config", "c.json", "--w-x", "14", "--model", "blinn", "--count", "20",
        ],
        dir.path(),
    ));
    for w in ["blinn", "shared", "n_max=64", "w_x=14"] {
        assert!(both.iter().any(|x| x == w), "`{w}` not in {both:?}");
    }
    assert!(!both.iter().any(|x| x == "w_x=12" || x == "phong"));
}
