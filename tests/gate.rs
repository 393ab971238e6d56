//! The gate itself: every fixture × every pair that must agree, the command-line verdicts,
//! and a smoke test that fails if nothing was actually compared.

mod common;

use common::{fixture_dir, sans};
use sans_oracle::check::check_fixtures;

#[test]
fn every_fixture_and_every_must_agree_pair_agrees_and_every_wrong_filter_is_rejected() {
    let results = check_fixtures(&fixture_dir(), &|_| {}).unwrap();
    // Smoke: something was really compared.
    assert!(results.len() >= 5, "fixtures found: {}", results.len());
    let mut compared = 0;
    for r in &results {
        assert_eq!(r.pairs.len(), 4, "{}", r.name);
        for p in &r.pairs {
            assert!(p.rows >= 3000, "{} {} vs {}: {} rows", r.name, p.a, p.b, p.rows);
            assert!(p.agrees(), "{}: {} vs {}: {:?}", r.name, p.a, p.b, p.outcome);
            // Tight: the worst difference uses well under the tolerance, but more than
            // nothing (the two sides really are different code).
            assert!(p.worst_ratio < 0.5, "{}: {} vs {} uses {:.2} of its tolerance", r.name, p.a, p.b, p.worst_ratio);
            compared += p.rows;
        }
        assert_eq!(r.controls.len(), 16);
        let passed: Vec<_> = r.controls_passed().map(|c| format!("{} {:?}", c.0, c.1)).collect();
        assert!(passed.is_empty(), "{}: wrong filters not rejected: {passed:?}", r.name);
        // Every control fails by far more than its tolerance.
        for (port, control, p) in &r.controls {
            assert!(p.worst_ratio > 10.0, "{}: {port} {control:?} only {:.1}× its tolerance", r.name, p.worst_ratio);
        }
    }
    assert!(compared >= 20 * 3000);
}

fn output(args: &[&str]) -> (i32, String, String) {
    let out = sans().args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn compare_exits_0_when_pairs_agree_and_1_with_the_known_differences_otherwise() {
    let mission = fixture_dir().join("thesis/calm-noisy/mission.dat");
    let m = mission.to_str().unwrap();
    let (code, stdout, _) = output(&["compare", "--mission", m, "--impls", "lisp-new,ref-new:lisp"]);
    assert_eq!(code, 0, "{stdout}");
    assert!(stdout.contains("agree"));
    let (code, stdout, _) = output(&["compare", "--mission", m, "--impls", "lisp-new,cpp-new"]);
    assert_eq!(code, 1);
    assert!(stdout.contains("first divergence: record"), "{stdout}");
    for known in ["start: ZeroState vs FirstRecord", "gps_record", "attitude_for_translation", "default gains", "float type"] {
        assert!(stdout.contains(known), "`{known}` missing from\n{stdout}");
    }
    let (code, stdout, _) = output(&["compare", "--mission", m, "--impls", "lisp-new,lisp-old"]);
    assert_eq!(code, 1);
    assert!(stdout.contains("variant: New vs Original"), "{stdout}");
    let (code, _, stderr) = output(&["compare", "--mission", m, "--impls", "lisp-new"]);
    assert_eq!(code, 1, "{stderr}");
}

#[test]
fn ladder_attributes_every_rung() {
    let mission = fixture_dir().join("thesis/calm-noisy/mission.dat");
    for variant in ["new", "old"] {
        let (code, stdout, stderr) = output(&["ladder", "--mission", mission.to_str().unwrap(), "--variant", variant]);
        assert_eq!(code, 0, "{stdout}{stderr}");
        let rungs: Vec<&str> = stdout.lines().skip(2).collect();
        assert!(rungs.len() >= 8, "{stdout}");
        for rung in &rungs {
            assert!(rung.contains("within") || rung.contains("differs by exactly"), "rung without a verdict: {rung}");
        }
        assert!(rungs.first().unwrap().contains(&format!("ref-{variant}:cpp")) && rungs.first().unwrap().contains("within"));
        assert!(rungs.last().unwrap().contains(&format!("lisp-{variant}")) && rungs.last().unwrap().contains("within"));
    }
}

#[test]
fn check_prints_the_table_and_writes_the_report() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("report");
    let (code, stdout, stderr) = output(&["check", "--fixtures", fixture_dir().to_str().unwrap(), "--report", report.to_str().unwrap()]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("5 fixtures, 20 pairs compared, 0 disagree"), "{stdout}");
    assert!(stdout.contains("80 run, 80 rejected"), "{stdout}");
    let files: Vec<String> = std::fs::read_dir(&report).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(files.iter().filter(|f| f.ends_with(".svg")).count() >= 5 * 10, "{files:?}");
    assert!(files.contains(&"check.txt".to_string()));
    let svg = std::fs::read_to_string(report.join("thesis-calm-clean-track-lisp-new.svg")).unwrap();
    assert!(svg.contains("true and estimated track"));
    let (code, _, stderr) = output(&["check", "--fixtures", dir.path().to_str().unwrap(), "--no-plots"]);
    assert_eq!(code, 1);
    assert!(stderr.contains("no fixture.toml"), "{stderr}");
}
