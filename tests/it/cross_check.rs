//! The literal ports against the thesis's own code, compiled with g++ and run in SBCL, on
//! missions and gains that have no stored originals (`tools/cross-check/run.sh`): the claim
//! "the ports are the originals" beyond the one stored mission. Needs `g++`, `sbcl` and
//! `python3`; `.ci/run` installs them, and without them the test says so and skips.

use crate::common;

use std::process::Command;

use common::{root, sans};

/// Comparisons `run.sh` makes: 16 C++ (2 variants × 2 gain sets × 4 missions), 16 LISP filter
/// (the same), 2 LISP simulations.
const COMPARISONS: usize = 34;

fn installed(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

fn missing(tools: &[&'static str]) -> Vec<&'static str> {
    tools.iter().copied().filter(|t| !installed(t)).collect()
}

#[test]
fn ports_match_the_compiled_and_interpreted_originals() {
    let missing = missing(&["g++", "sbcl", "python3"]);
    if !missing.is_empty() {
        common::skip_or_fail_in_ci(&format!("{missing:?} not installed; the cross-check runs where they are (.ci/run installs them)"));
        return;
    }
    let out = Command::new("bash")
        .arg(root().join("tools/cross-check/run.sh"))
        .env("SANS", env!("CARGO_BIN_EXE_sans"))
        .env("SANS_CPP_CACHE", common::cpp_cache())
        .current_dir(root())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let report = format!("{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "cross-check failed:\n{report}");
    let verdicts: Vec<&str> = stdout
        .lines()
        .map(str::trim_end)
        .filter(|l| !l.is_empty())
        .collect();
    assert_eq!(verdicts.len(), COMPARISONS, "{report}");
    for line in verdicts {
        assert!(
            line.ends_with("bad 0") || line.contains(" ok "),
            "not identical: {line}\n{report}"
        );
    }
}

/// The comparer itself can fail: a LISP output written from the port's own states agrees, one
/// changed digit or one missing row does not (else the cross-check could pass on anything).
#[test]
fn the_lisp_comparer_detects_a_changed_value_and_a_missing_row() {
    if !missing(&["python3"]).is_empty() {
        common::skip_or_fail_in_ci("python3 not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let ours = dir.path().join("ours.csv");
    let mission = root().join("fixtures/thesis/calm-noisy/mission.dat");
    let status = sans()
        .args(["run", "--impl", "lisp-new", "--mission"])
        .arg(&mission)
        .arg("--out")
        .arg(&ours)
        .output()
        .unwrap()
        .status;
    assert!(status.success());
    let mut reader = csv::Reader::from_path(&ours).unwrap();
    let headers = reader.headers().unwrap().clone();
    let columns = [
        "time",
        "bias_p",
        "bias_q",
        "bias_r",
        "roll",
        "pitch",
        "heading",
        "v_north",
        "v_east",
        "north",
        "east",
        "current_north",
        "current_east",
    ];
    let index: Vec<usize> = columns
        .iter()
        .map(|c| headers.iter().position(|h| h == *c).unwrap())
        .collect();
    let lines: Vec<String> = reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            index
                .iter()
                .map(|&i| r[i].to_string())
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect();
    // The three cases in one call of the batch comparer run.sh uses (compare.py), each a
    // request `cmp.N`: the LISP output as written, one value changed, the last row missing.
    let mut changed = lines.clone();
    changed[1500] = format!("1{}", changed[1500]); // the time 150.0 becomes 1150.0
    let cases = [&lines[..], &changed[..], &lines[..lines.len() - 1]];
    for (k, lisp) in cases.iter().enumerate() {
        let path = dir.path().join(format!("lisp.{k}.txt"));
        std::fs::write(&path, lisp.join("\n") + "\n").unwrap();
        let request = format!("lisp\tcase {k}\t{}\t{}\n", path.display(), ours.display());
        std::fs::write(dir.path().join(format!("cmp.{}", k + 1)), request).unwrap();
    }
    let out = Command::new("python3")
        .arg(root().join("tools/cross-check/compare.py"))
        .arg(dir.path())
        .arg(cases.len().to_string())
        .output()
        .unwrap();
    let verdicts = String::from_utf8_lossy(&out.stdout).into_owned();
    let verdicts: Vec<&str> = verdicts.lines().map(str::trim_end).collect();
    assert_eq!(verdicts.len(), cases.len(), "{verdicts:?}");
    assert!(verdicts[0].ends_with("bad 0"), "{}", verdicts[0]);
    assert!(verdicts[1].ends_with("bad 1"), "{}", verdicts[1]);
    assert!(verdicts[2].ends_with("bad 1"), "{}", verdicts[2]);
}
