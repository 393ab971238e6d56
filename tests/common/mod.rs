//! Helpers shared by the conformance tests: every test that runs an implementation on a
//! fixture goes through [`run`], every test that lists fixtures through [`fixtures`].
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use sans_oracle::gains::Gains;
use sans_oracle::implementations::{lookup, Run, RunOptions};
use sans_oracle::manifest::Manifest;
use sans_oracle::mission::{read_mission, Mission};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn fixture_dir() -> PathBuf {
    root().join("fixtures")
}

/// The originals' folder inside the fixtures.
pub fn originals() -> PathBuf {
    fixture_dir().join("originals/thesis-calm-clean")
}

/// Every fixture manifest under `fixtures/`, sorted.
pub fn fixtures() -> Vec<(PathBuf, Manifest)> {
    let mut out = vec![];
    let mut stack = vec![fixture_dir()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.file_name().is_some_and(|n| n == "fixture.toml") {
                let manifest = Manifest::read(&path).unwrap();
                out.push((path, manifest));
            }
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    assert!(out.len() >= 5, "the fixtures are missing");
    out
}

pub fn mission_of(manifest_path: &Path, manifest: &Manifest) -> Mission {
    read_mission(&manifest.mission_path(manifest_path).unwrap()).unwrap()
}

/// Runs `id` with `gains` (e.g. `"k1=0.5"`) and every artifact requested.
pub fn run(id: &str, mission: &Mission, gains: &str) -> Run {
    let implementation = lookup(id).unwrap();
    implementation
        .run(mission, &Gains::parse(gains).unwrap(), RunOptions { script: true, estimate: id.starts_with("lisp") })
        .unwrap()
}

/// Whitespace-separated numbers of a text file, line by line.
pub fn table(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(str::to_string).collect())
        .collect()
}

/// The `sans` binary built for the tests.
pub fn sans() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_sans"))
}
