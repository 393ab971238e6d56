//! The gate itself: every fixture × every pair that must agree, the command-line verdicts,
//! and smoke checks derived from the fixtures found (a new fixture never needs a new number
//! here).

use crate::common;

use common::{fixture_dir, fixtures, mission_of, sans};
use sans_oracle::implementations::Run;
use sans_oracle::io::gains::GainOverrides;
use sans_oracle::io::mission::Mission;
use sans_oracle::io::states::column;
use sans_oracle::judge::check::{check_fixtures, never_rejected, FixtureResult};
use sans_oracle::judge::compare::{compare_runs, feedback, Outcome};
use sans_oracle::judge::negative::{Standing, CONTROLS};
use sans_oracle::judge::tolerance::{bound_for, Tolerances};
use sans_oracle::registry::{must_agree_pairs, pair_variant};

fn run_of<'a>(result: &'a FixtureResult, id: &str) -> &'a Run {
    let found: Vec<_> = result.runs.iter().filter(|r| r.0 == id).collect();
    assert_eq!(found.len(), 1, "{}: exactly one run of {id}", result.name);
    &found[0].1
}

/// Rows a comparison covers: one per record, or up to where both stopped or it became
/// undecidable (which the fixture's `coverage` must allow).
fn expected_rows(mission: &Mission, outcome: &Outcome) -> usize {
    match outcome {
        Outcome::BothStopped { a, .. } => a.index,
        Outcome::Undecidable { row, .. } => *row,
        _ => mission.records.len(),
    }
}

#[test]
fn every_fixture_and_every_must_agree_pair_agrees_and_every_wrong_filter_is_rejected() {
    let found = fixtures();
    let results = check_fixtures(&fixture_dir(), &|_| {}).unwrap();
    assert_eq!(
        results.len(),
        found.len(),
        "every fixture discovered is checked"
    );
    for (r, (path, manifest)) in results.iter().zip(&found) {
        assert_eq!(r.name, manifest.name);
        let mission = mission_of(path, manifest);
        let named: Vec<(&str, &str)> = r
            .pairs
            .iter()
            .map(|p| (p.a.as_str(), p.b.as_str()))
            .collect();
        assert_eq!(
            named,
            must_agree_pairs()
                .into_iter()
                .map(|(a, b, _)| (a, b))
                .collect::<Vec<_>>(),
            "{}: every must-agree pair, once",
            r.name
        );
        for p in &r.pairs {
            assert!(
                !p.disagrees() && p.covered() >= r.expected_coverage,
                "{}: {} vs {}: {:?}, {}",
                r.name,
                p.a,
                p.b,
                p.outcome,
                p.coverage()
            );
            assert_eq!(
                p.rows,
                expected_rows(&mission, &p.outcome),
                "{}: {} vs {} compared every row",
                r.name,
                p.a,
                p.b
            );
            // The pair compared exactly the runs it names: the same comparison made afresh
            // from each id's own run gives the same result.
            let (a, b) = (
                common::run(&p.a, &mission, ""),
                common::run(&p.b, &mission, ""),
            );
            assert_eq!(
                run_of(r, &p.a).states,
                a.states,
                "{}: the run of {}",
                r.name,
                p.a
            );
            assert_eq!(
                run_of(r, &p.b).states,
                b.states,
                "{}: the run of {}",
                r.name,
                p.b
            );
            assert_eq!(
                &compare_runs(
                    (&p.a, &a),
                    (&p.b, &b),
                    p.class,
                    &GainOverrides::default(),
                    &mission
                ),
                p
            );
            // Tight: the worst difference uses well under the tolerance, which is the shadow's
            // and within the thesis-scale bounds.
            assert!(
                p.worst_ratio < 0.5,
                "{}: {} vs {} uses {:.2} of its tolerance",
                r.name,
                p.a,
                p.b,
                p.worst_ratio
            );
            assert_within_bounds(&format!("{} {} vs {}", r.name, p.a, p.b), p, &mission);
        }
        // Each named gain set: every must-agree pair, under the set's gains, on every row.
        assert_eq!(
            r.gain_sets.iter().map(|g| &g.set).collect::<Vec<_>>(),
            manifest.gains.iter().collect::<Vec<_>>(),
            "{}: every gain set, once",
            r.name
        );
        for (k, g) in r.gain_sets.iter().enumerate() {
            let named: Vec<(&str, &str)> = g
                .pairs
                .iter()
                .map(|p| (p.a.as_str(), p.b.as_str()))
                .collect();
            assert_eq!(
                named,
                must_agree_pairs()
                    .into_iter()
                    .map(|(a, b, _)| (a, b))
                    .collect::<Vec<_>>(),
                "{} [{}]",
                r.name,
                g.set.name
            );
            for p in &g.pairs {
                let what = format!("{} [{}] {} vs {}", r.name, g.set.name, p.a, p.b);
                assert!(
                    !p.disagrees() && p.covered() >= r.expected_coverage,
                    "{what}: {:?}, {}",
                    p.outcome,
                    p.coverage()
                );
                assert_eq!(
                    p.rows,
                    expected_rows(&mission, &p.outcome),
                    "{what}: every row"
                );
                assert!(
                    p.worst_ratio < 0.5,
                    "{what} uses {:.2} of its tolerance",
                    p.worst_ratio
                );
                assert_within_bounds(&what, p, &mission);
                // Made afresh under the last set's gains (a set paired with the wrong gains
                // or runs shows there; each set again would double the test's cost).
                if k + 1 < r.gain_sets.len() {
                    continue;
                }
                let (a, b) = (
                    common::run(&p.a, &mission, &g.set.text()),
                    common::run(&p.b, &mission, &g.set.text()),
                );
                assert_eq!(
                    &compare_runs(
                        (&p.a, &a),
                        (&p.b, &b),
                        p.class,
                        &g.set.gains().unwrap(),
                        &mission
                    ),
                    p,
                    "{what}: under the set's gains"
                );
            }
        }
        let applicable = CONTROLS.iter().filter(|c| c.applies(&mission)).count();
        assert_eq!(
            r.controls.len(),
            4 * applicable,
            "{}: every applicable control against every port",
            r.name
        );
        let passed: Vec<_> = r
            .controls_passed()
            .map(|(set, c)| format!("{set:?} {} {:?}", c.port, c.control))
            .collect();
        assert!(
            passed.is_empty(),
            "{}: wrong filters not rejected: {passed:?}",
            r.name
        );
        // Every gain set runs every applicable control against every port too.
        for g in &r.gain_sets {
            assert_eq!(
                g.controls.len(),
                r.controls.len(),
                "{} [{}]",
                r.name,
                g.set.name
            );
        }
        // The controls wrong from the first record fail by far more than their tolerance; the
        // late ones (small errors where the tolerance is largest) by a margin printed here.
        for c in r
            .controls
            .iter()
            .filter(|c| c.standing == Standing::Rejected)
        {
            let early = CONTROLS[..4].contains(&c.control);
            eprintln!(
                "{}: {} {}: {:.1}× its tolerance",
                r.name,
                c.port,
                c.control.name(),
                c.result.worst_ratio
            );
            assert!(
                c.result.worst_ratio > if early { 10.0 } else { 1.0 },
                "{}: {} {:?} only {:.1}× its tolerance",
                r.name,
                c.port,
                c.control,
                c.result.worst_ratio
            );
        }
    }
    // Whatever a fixture cannot show, every control kind is rejected against every port on
    // some fixture and gain set: the gate is seen to catch each error.
    assert_eq!(
        never_rejected(&results),
        [],
        "controls no fixture and gain set rejected"
    );
}

/// A must-agree pair is decided by its shadow, and its largest tolerances are within the
/// bounds of TOLERANCES.md at every gain (K1 = K2 = 0 included).
fn assert_within_bounds(
    what: &str,
    p: &sans_oracle::judge::compare::PairResult,
    mission: &Mission,
) {
    assert!(p.measured, "{what}: decided by its shadow");
    let (largest, limit) = (p.largest_tolerance, bound_for(mission));
    assert!(
        largest.position <= limit.position && largest.velocity <= limit.velocity,
        "{what}: {largest}"
    );
    assert!(
        largest.current <= limit.current && largest.attitude <= limit.attitude,
        "{what}: {largest}"
    );
}

/// An offset of the bounds' size (0.1 ft north, 0.01 ft/s north velocity, 10⁻⁴ rad heading at
/// the thesis's scale; the late controls' offsets) on any one submerged record is rejected by
/// every must-agree pair, on every fixture, under the defaults and every gain set: on every
/// row of every leg, the tolerance plus the pair's own difference is below the offset.
#[test]
fn an_offset_on_any_submerged_record_is_rejected_at_every_gain() {
    use sans_oracle::judge::compare::tolerances_of;
    use sans_oracle::judge::negative::legs;
    use sans_oracle::judge::shadow::Shadow;
    let mut rows_checked = 0;
    for (path, manifest) in fixtures() {
        let mission = mission_of(&path, &manifest);
        let offsets: Vec<(usize, f64)> = CONTROLS
            .iter()
            .filter_map(|c| c.late_offset(&mission))
            .collect();
        assert_eq!(offsets.len(), 3, "north, velocity, heading");
        let mut submerged = vec![false; mission.records.len()];
        for (start, end) in legs(&mission) {
            submerged[start..end].fill(true);
        }
        let sets = std::iter::once(String::new()).chain(manifest.gains.iter().map(|g| g.text()));
        for set in sets {
            let gains = GainOverrides::parse(&set).unwrap();
            for (a, b, class) in must_agree_pairs() {
                let (port, reference) = (
                    common::run(a, &mission, &set),
                    common::run(b, &mission, &set),
                );
                let shadow = Shadow::of_pair(a, b, class, &gains, &mission)
                    .expect("a must-agree pair has a shadow");
                let mut tolerances = tolerances_of(class, feedback(&gains, a, b), Some(&shadow));
                for (k, ((x, y), record)) in port
                    .states
                    .rows
                    .iter()
                    .zip(&reference.states.rows)
                    .zip(&mission.records)
                    .enumerate()
                {
                    let tol = tolerances.next_of(k, x, record);
                    if !submerged[k] {
                        continue;
                    }
                    for &(c, offset) in &offsets {
                        let own = (x.values[c].unwrap() - y.values[c].unwrap()).abs();
                        assert!(tol[c].unwrap() + own < offset, "{} [{set}] {a} vs {b}: row {k}, column {c}: tolerance {:e} + {own:e} ≥ {offset}", manifest.name, tol[c].unwrap());
                    }
                    rows_checked += 1;
                }
            }
        }
    }
    eprintln!("{rows_checked} submerged rows checked");
    assert!(rows_checked > 0, "the fixtures have submerged legs");
}

#[test]
fn every_tolerance_is_finite_on_every_row_and_within_the_derived_bounds() {
    for (path, manifest) in fixtures() {
        let mission = mission_of(&path, &manifest);
        for (a, b, class) in must_agree_pairs() {
            let run = common::run(a, &mission, "");
            let variant = pair_variant(a, b).expect("a must-agree pair shares its variant");
            let ctx = feedback(&GainOverrides::default(), a, b);
            assert_eq!(ctx.variant, Some(variant));
            let mut tolerances = Tolerances::new(class, ctx);
            for (k, (row, record)) in run.states.rows.iter().zip(&mission.records).enumerate() {
                let tol = tolerances.next(row, record);
                for (c, t) in tol.iter().enumerate().skip(1) {
                    let t = t.unwrap_or_else(|| {
                        panic!(
                            "{}: {a}: row {k}: column {c} has no tolerance",
                            manifest.name
                        )
                    });
                    assert!(
                        t.is_finite() && t >= 0.0,
                        "{}: {a}: row {k}: column {c}: tolerance {t}",
                        manifest.name
                    );
                }
            }
            // The linearised bound (the upper bound the shadow estimate is capped by) is finite;
            // the decided tolerances are within the bounds (`assert_within_bounds`).
            eprintln!(
                "{} {a} vs {b}: linearised {}",
                manifest.name,
                tolerances.largest()
            );
        }
    }
}

#[test]
fn ten_feet_north_from_record_500_is_caught_on_every_fixture_and_pair() {
    for (path, manifest) in fixtures() {
        let mission = mission_of(&path, &manifest);
        let from = 500.min(mission.records.len() / 2);
        for (a, b, class) in must_agree_pairs() {
            let (port, mut reference) =
                (common::run(a, &mission, ""), common::run(b, &mission, ""));
            for row in reference.states.rows.iter_mut().skip(from) {
                row.values[column::NORTH] = row.values[column::NORTH].map(|n| n + 10.0);
            }
            let r = compare_runs(
                (a, &port),
                (b, &reference),
                class,
                &GainOverrides::default(),
                &mission,
            );
            let Outcome::Diverged(d) = &r.outcome else {
                panic!("{}: {a} vs {b}: {:?}", manifest.name, r.outcome)
            };
            assert_eq!(
                (d.row, d.column),
                (from, "north"),
                "{}: {a} vs {b}",
                manifest.name
            );
        }
    }
}

fn output(args: &[&str]) -> (i32, String, String) {
    let out = sans().args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn compare_exits_0_when_pairs_agree_and_1_with_the_known_differences_otherwise() {
    let mission = fixture_dir().join("thesis/calm-noisy/mission.dat");
    let m = mission.to_str().unwrap();
    let (code, stdout, _) = output(&[
        "compare",
        "--mission",
        m,
        "--impls",
        "lisp-new,ref-new:lisp",
    ]);
    assert_eq!(code, 0, "{stdout}");
    assert!(stdout.contains("agree"));
    assert!(
        stdout.contains("largest tolerance: position ")
            && stdout.contains(" ft, velocity ")
            && stdout.contains(" ft/s, current ")
            && stdout.contains(" rad"),
        "{stdout}"
    );
    let (code, stdout, _) = output(&["compare", "--mission", m, "--impls", "lisp-new,cpp-new"]);
    assert_eq!(code, 1);
    assert!(stdout.contains("first divergence: record"), "{stdout}");
    for known in [
        "start: ZeroState vs FirstRecord",
        "gps_record",
        "attitude_for_translation",
        "default gains",
        "float type",
    ] {
        assert!(stdout.contains(known), "`{known}` missing from\n{stdout}");
    }
    let (code, stdout, _) = output(&["compare", "--mission", m, "--impls", "lisp-new,lisp-old"]);
    assert_eq!(code, 1);
    assert!(stdout.contains("variant: New vs Original"), "{stdout}");
    let (code, _, stderr) = output(&["compare", "--mission", m, "--impls", "lisp-new"]);
    assert_eq!(code, 2, "{stderr}");
}

#[test]
fn compare_rejects_every_negative_control_by_its_id() {
    let mission = fixture_dir().join("thesis/calm-noisy/mission.dat");
    for (port, reference, _) in must_agree_pairs() {
        for control in CONTROLS {
            let wrong = format!("{reference}!{}", control.name());
            let (code, stdout, stderr) = output(&[
                "compare",
                "--mission",
                mission.to_str().unwrap(),
                "--impls",
                &format!("{port},{wrong}"),
            ]);
            assert_eq!(code, 1, "{wrong}: {stdout}{stderr}");
            assert!(
                stdout.contains("DIVERGED") && stdout.contains("negative control"),
                "{wrong}: {stdout}"
            );
        }
    }
    let (code, _, stderr) = output(&[
        "compare",
        "--mission",
        mission.to_str().unwrap(),
        "--impls",
        "lisp-new,ref-new:lisp!NoSuchControl",
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("unknown negative control") && stderr.contains("!NorthOffsetSubmerged"),
        "{stderr}"
    );
}

#[test]
fn ladder_attributes_every_rung() {
    let mission = fixture_dir().join("thesis/calm-noisy/mission.dat");
    for variant in ["new", "old"] {
        let (code, stdout, stderr) = output(&[
            "ladder",
            "--mission",
            mission.to_str().unwrap(),
            "--variant",
            variant,
            "--format",
            "json",
        ]);
        assert_eq!(code, 0, "{stdout}{stderr}");
        let report: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(report["schema"], "sans-results/1");
        assert_eq!(report["unexplained"], 0);
        let rungs = report["rungs"].as_array().unwrap();
        assert!(rungs.len() >= 8, "{stdout}");
        assert_eq!(rungs[0]["outcome"], "start");
        assert_eq!(rungs[0]["label"], format!("cpp-{variant}"));
        for rung in &rungs[1..] {
            let outcome = rung["outcome"].as_str().unwrap();
            assert!(
                outcome == "within" || outcome == "explained",
                "rung without an attribution: {rung}"
            );
            assert_eq!(rung["comparison"]["agrees"], outcome == "within");
        }
        assert_eq!(rungs[1]["label"], format!("ref-{variant}:cpp"));
        assert_eq!(
            rungs[1]["outcome"], "within",
            "the reference with C++ semantics agrees with the C++ port"
        );
        assert_eq!(rungs.last().unwrap()["label"], format!("lisp-{variant}"));
        assert_eq!(
            rungs.last().unwrap()["outcome"],
            "within",
            "the LISP port agrees with the reference with LISP semantics"
        );

        // The text says the same, wrapped to the width asked for.
        let out = sans()
            .args([
                "ladder",
                "--mission",
                mission.to_str().unwrap(),
                "--variant",
                variant,
            ])
            .env("COLUMNS", "90")
            .output()
            .unwrap();
        let text = String::from_utf8(out.stdout).unwrap();
        assert_eq!(out.status.code(), Some(0));
        for line in text.lines() {
            assert!(
                line.chars().count() <= 90,
                "wider than COLUMNS=90: {line:?}"
            );
        }
        for rung in rungs {
            let verdict: String = rung["verdict"]
                .as_str()
                .unwrap()
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ");
            let rung_lines: Vec<&str> = text
                .lines()
                .skip_while(|l| !l.starts_with(rung["label"].as_str().unwrap()))
                .take_while(|l| {
                    l.starts_with("    ") || l.starts_with(rung["label"].as_str().unwrap())
                })
                .collect();
            let shown = rung_lines
                .join(" ")
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ");
            assert!(shown.contains(&verdict), "{verdict:?} not in {shown:?}");
        }
    }
}

#[test]
fn check_prints_the_table_and_writes_the_report() {
    let found = fixtures();
    let checked = common::checked();
    let (report, stdout) = (&checked.out, &checked.stdout);
    assert_eq!(checked.code, Some(0), "{stdout}{}", checked.stderr);
    assert!(stdout.contains(&common::check_summary(&found)), "{stdout}");
    // Every applicable control against every port, under the defaults and every gain set.
    let controls: usize = found
        .iter()
        .map(|(p, m)| {
            (1 + m.gains.len())
                * 4
                * CONTROLS
                    .iter()
                    .filter(|c| c.applies(&mission_of(p, m)))
                    .count()
        })
        .sum();
    let line = stdout.replace("\n    ", " ");
    assert!(
        line.contains(&format!("every gain set: {controls} run, "))
            && line.contains(" 0 NOT REJECTED"),
        "{stdout}"
    );
    let files: Vec<String> = std::fs::read_dir(report)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    for (_, manifest) in &found {
        for plot in [
            "error",
            "divergence",
            "depth",
            "roll",
            "track-lisp-new",
            "track-cpp-old",
        ] {
            assert!(
                files.contains(&format!("{}-{plot}.svg", manifest.name)),
                "{} {plot}: {files:?}",
                manifest.name
            );
        }
        // Differences of 1e-13 and tolerances of 1 ft on one axis: the divergence plot's is
        // logarithmic (ticks at powers of ten).
        let texts = svg_texts(&report.join(format!("{}-divergence.svg", manifest.name)));
        let decades = texts
            .iter()
            .filter(|t| {
                t.strip_prefix("1e")
                    .is_some_and(|e| e.parse::<i32>().is_ok())
            })
            .count();
        assert!(
            decades >= 3,
            "{}: the divergence plot's axis is not logarithmic: {texts:?}",
            manifest.name
        );
    }
    assert!(files.contains(&"check.txt".to_string()));
    // index.html: the verdict table first, then the contents, a link to every fixture's own
    // page, which has its plots inline and a way back.
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    let verdicts = html.find("<h2>Verdicts</h2>").expect("a verdict table");
    for (_, manifest) in &found {
        let page = sans_oracle::render::report::fixture_page(&manifest.name);
        let link = html
            .find(&format!("<li><a href=\"{page}\">{}</a>", manifest.name))
            .unwrap_or_else(|| panic!("{} has no link", manifest.name));
        assert!(verdicts < link);
        let own = std::fs::read_to_string(report.join(&page)).unwrap();
        assert!(
            own.contains(&format!("<h2 id=\"{}\">", manifest.name))
                && own.contains("<a href=\"index.html\">"),
            "{page}"
        );
        assert!(
            own.matches("<figure><svg").count() >= 3,
            "{page}: its plots inline"
        );
        assert!(
            !own.contains("<script")
                && !own
                    .replace("http://www.w3.org/2000/svg", "")
                    .contains("http"),
            "{page}: self-contained"
        );
        assert_eq!(
            html.matches(&format!(
                "<tr><td class=l><a href=\"{page}\">{}</a>",
                manifest.name
            ))
            .count(),
            (1 + manifest.gains.len()) * must_agree_pairs().len(),
            "{}: one row per pair and gain set",
            manifest.name
        );
        for set in &manifest.gains {
            assert_eq!(
                html.matches(&format!("\">{}</a> [{}]</td>", manifest.name, set.name))
                    .count(),
                must_agree_pairs().len(),
                "{} [{}]",
                manifest.name,
                set.name
            );
        }
    }
    let pairs: usize = found
        .iter()
        .map(|(_, m)| (1 + m.gains.len()) * must_agree_pairs().len())
        .sum();
    assert!(
        html.contains(&format!("{pairs} pairs compared, 0 disagree"))
            && html.find("pairs compared") < html.find("<table>"),
        "the count comes first"
    );
    let verdict_section = html.split("<h2 id=\"controls\">").next().unwrap();
    assert_eq!(
        verdict_section.matches("<details><summary>").count(),
        found.iter().filter(|(_, m)| !m.gains.is_empty()).count(),
        "each fixture's gain sets folded"
    );

    assert!(
        !html.contains("<script")
            && !html
                .replace("http://www.w3.org/2000/svg", "")
                .contains("http"),
        "self-contained: no script, nothing fetched"
    );
    assert!(
        html.contains("R95") && html.contains("worst/tol</b>: the largest"),
        "statistics and the meaning of worst/tol"
    );
    let text = std::fs::read_to_string(report.join("check.txt")).unwrap();
    assert!(
        text.starts_with(&format!("sans {} · commit ", env!("CARGO_PKG_VERSION")))
            && text.contains("\ncommand: ")
            && text.contains("gains: each implementation's own defaults"),
        "{text}"
    );
    assert!(
        stdout.contains("max |Δpos| ft")
            && stdout.contains("worst/tol: the largest |a − b| / tolerance")
            && stdout.contains("navigation error (ft)"),
        "{stdout}"
    );
    // --fixture NAME: that fixture: its pairs alone, and the report folder replaced as a whole (the
    // other fixtures' plots are gone). On a copy of the shared report.
    let (one_path, one) = &common::fixture_with_fewest_gain_sets();
    let one_found = [(one_path.clone(), one.clone())];
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("report");
    common::copy_tree(&checked.out, &report);
    let (code, stdout, stderr) = output(&[
        "check",
        "--fixtures",
        fixture_dir().to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--fixture",
        &one.name,
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(
        stdout.contains(&common::check_summary(&one_found)),
        "{stdout}"
    );
    let files: Vec<String> = std::fs::read_dir(&report)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        files.iter().all(
            |f| ["check.txt", "check.json", "index.html", ".sans-output"].contains(&f.as_str())
                || f.starts_with(&format!("{}-", one.name))
                || *f == sans_oracle::render::report::fixture_page(&one.name)
        ),
        "no stale plots: {files:?}"
    );
    let (code, _, stderr) = output(&[
        "check",
        "--fixtures",
        fixture_dir().to_str().unwrap(),
        "--fixture",
        "no-such-fixture",
        "--no-plots",
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--fixture: no fixture named `no-such-fixture`"),
        "{stderr}"
    );
    let (code, _, stderr) = output(&[
        "check",
        "--fixtures",
        dir.path().to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("no fixture.toml"), "{stderr}");
}

/// A fixture folder holding one copy of a thesis fixture whose mission text is `edit`ed.
fn edited_fixture(edit: impl Fn(&str) -> String) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let source = fixture_dir().join("thesis/calm-clean");
    let target = dir.path().join("edited");
    std::fs::create_dir_all(&target).unwrap();
    let manifest = std::fs::read_to_string(source.join("fixture.toml"))
        .unwrap()
        .replace("name = \"thesis-calm-clean\"", "name = \"edited\"");
    std::fs::write(target.join("fixture.toml"), manifest).unwrap();
    std::fs::write(
        target.join("mission.dat"),
        edit(&std::fs::read_to_string(source.join("mission.dat")).unwrap()),
    )
    .unwrap();
    dir
}

#[test]
fn check_exits_1_on_a_disagreement_and_2_on_bad_input() {
    // A nose-up specific force beyond g at record 1500: the C++ goes on in NaN (C8), the
    // reference stops (pitch is never skipped): the C++ pairs disagree.
    let steep = edited_fixture(|text| {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut fields: Vec<&str> = lines[1500].split_whitespace().collect();
        fields[1] = "40.0";
        lines[1500] = fields.join("   ");
        lines.join("\n") + "\n"
    });
    let (code, stdout, stderr) = output(&[
        "check",
        "--fixtures",
        steep.path().to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(
        stdout.contains("FAILED") && !stdout.contains("0 disagree"),
        "{stdout}"
    );
    // The LISP pairs both stop at that record (L8): reported, not silent.
    assert!(
        stdout.contains("stopped") && stdout.contains("both stopped at record 1500"),
        "{stdout}"
    );
    // Seventeen numbers on a line: bad input, named by file and line.
    let long = edited_fixture(|text| text.replacen('\n', " 7\n", 1));
    let (code, _, stderr) = output(&[
        "check",
        "--fixtures",
        long.path().to_str().unwrap(),
        "--no-plots",
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("mission.dat:1: expected 16 fields, found 17"),
        "{stderr}"
    );
}

/// A gain set whose snapshots name an implementation other than a port: bad input, named by
/// its manifest, the set and the ports the registry has (whatever ports it has), and the
/// last report left as it was.
#[test]
fn a_gain_set_naming_no_port_is_refused_with_its_manifest() {
    let fixture = edited_fixture(str::to_string);
    let report = tempfile::tempdir().unwrap();
    let report = report.path().join("report");
    let check = || {
        output(&[
            "check",
            "--fixtures",
            fixture.path().to_str().unwrap(),
            "--no-plots",
            "--report",
            report.to_str().unwrap(),
        ])
    };
    assert_eq!(check().0, 0, "the fixture as copied checks");
    let before = common::tree_bytes(&report);
    let manifest = fixture.path().join("edited/fixture.toml");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let set = "\n[[gains]]\nname = \"A\"\nimpls = [\"ref-new:lisp\"]\n";
    std::fs::write(&manifest, text + set).unwrap();
    let (code, _, stderr) = check();
    assert_eq!(
        common::tree_bytes(&report),
        before,
        "the last report is kept byte for byte"
    );
    let ports: Vec<&str> = sans_oracle::registry::ports()
        .map(|e| e.id.as_str())
        .collect();
    let expected = format!(
        "`A`: impls: expected one of {}, found `ref-new:lisp`",
        ports.join(", ")
    );
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("fixture.toml: [[gains]]") && stderr.contains(&expected),
        "{stderr}"
    );
}

#[test]
fn a_fixture_added_as_a_user_would_keeps_check_green() {
    // A copy of fixtures/ with one more generated mission, made by `sans simulate --manifest`.
    let dir = tempfile::tempdir().unwrap();
    common::copy_tree(&fixture_dir(), dir.path());
    let extra = dir.path().join("thesis/extra-sim-ref");
    std::fs::create_dir_all(&extra).unwrap();
    let (mission, manifest) = (extra.join("mission.csv"), extra.join("fixture.toml"));
    let args = [
        "simulate",
        "--generator",
        "sim-ref",
        "--noise",
        "thesis",
        "--seed",
        "7",
        "--out",
        mission.to_str().unwrap(),
        "--manifest",
        manifest.to_str().unwrap(),
        "--name",
        "extra-sim-ref",
    ];
    let (code, _, stderr) = output(&args);
    assert_eq!(code, 0, "{stderr}");
    let found = sans_oracle::io::manifest::discover_fixtures(dir.path()).unwrap();
    assert_eq!(found.len(), fixtures().len() + 1);
    // The fixtures already there are checked by the gate (`common::checked`); the new one
    // checks green beside them.
    let (code, stdout, stderr) = output(&[
        "check",
        "--fixtures",
        dir.path().to_str().unwrap(),
        "--fixture",
        "extra-sim-ref",
        "--no-plots",
        "--report",
        dir.path().join("report").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    let added: Vec<_> = found
        .into_iter()
        .filter(|(_, m)| m.name == "extra-sim-ref")
        .collect();
    assert!(stdout.contains(&common::check_summary(&added)), "{stdout}");
    assert!(stdout.contains("extra-sim-ref"), "{stdout}");
}

#[test]
fn the_json_results_parse_back_and_say_what_the_tables_say() {
    let found = fixtures();
    let checked = common::checked();
    assert_eq!(checked.code, Some(0), "{}", checked.stderr);
    let saved = std::fs::read_to_string(checked.out.join("check.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&saved).expect("check.json is JSON");
    assert_eq!(v["schema"], "sans-results/1");
    assert_eq!(v["disagreements"], 0);
    let fixtures_json = v["fixtures"].as_array().unwrap();
    assert_eq!(fixtures_json.len(), found.len());
    for (f, (_, manifest)) in fixtures_json.iter().zip(&found) {
        assert_eq!(f["name"], manifest.name.as_str());
        let pairs = f["pairs"].as_array().unwrap();
        assert_eq!(pairs.len(), must_agree_pairs().len());
        for p in pairs {
            assert_eq!(p["agrees"], true, "{p}");
            assert!(p["worst_ratio"].as_f64().unwrap() <= 1.0);
            assert!(p["largest_tolerance"]["position_ft"].as_f64().unwrap() > 0.0);
        }
        assert!(f["negative_controls_not_rejected"]
            .as_array()
            .unwrap()
            .is_empty());
        assert!(f["navigation"]
            .as_array()
            .unwrap()
            .iter()
            .all(|n| n["rms_ft"].as_f64().is_some()));
    }
    // --format json prints what the report folder keeps (on the fixture with the fewest gain
    // sets, the cheapest to check again).
    let (_, fewest) = found.iter().min_by_key(|(_, m)| m.gains.len()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("report");
    let (code, stdout, stderr) = output(&[
        "check",
        "--fixtures",
        fixture_dir().to_str().unwrap(),
        "--fixture",
        &fewest.name,
        "--report",
        report.to_str().unwrap(),
        "--no-plots",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{stderr}");
    let printed: serde_json::Value =
        serde_json::from_str(&stdout).expect("check --format json is JSON");
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("check.json")).unwrap()).unwrap();
    assert_eq!(printed, saved, "the report folder keeps the same JSON");
    assert_eq!(printed["fixtures"][0]["name"], fewest.name.as_str());
    // compare: a known-different pair is a disagreement with its first divergence.
    let mission = fixture_dir().join("thesis/calm-noisy/mission.dat");
    let (code, stdout, _) = output(&[
        "compare",
        "--mission",
        mission.to_str().unwrap(),
        "--impls",
        "lisp-new,ref-new:lisp,cpp-new",
        "--format",
        "json",
    ]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let pairs = v["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 3);
    assert_eq!(
        (
            pairs[0]["a"].as_str(),
            pairs[0]["b"].as_str(),
            pairs[0]["agrees"].as_bool()
        ),
        (Some("lisp-new"), Some("ref-new:lisp"), Some(true))
    );
    assert!(
        pairs.iter().any(|p| p["agrees"].as_bool() == Some(false)
            && p["detail"].as_str().unwrap().contains("first divergence")),
        "{stdout}"
    );
}

/// The texts of an SVG's `<text>` elements (a plot's title, labels and ticks).
fn svg_texts(path: &std::path::Path) -> Vec<String> {
    let svg = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            t.split_once('>')
                .and_then(|(_, rest)| rest.split_once('<'))
                .map(|(text, _)| text.trim().to_string())
        })
        .collect()
}

/// A fixture gain set naming K1 alone (the LISP's angle-error-gain, and so its K2 too): every
/// must-agree pair agrees under it, the LISP's port and reference reading it alike.
#[test]
fn a_gain_set_naming_one_gain_is_checked_like_any() {
    let (path, _) = common::fixture_with_fewest_gain_sets();
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path().join("fixture");
    common::copy_tree(path.parent().unwrap(), &copy);
    let manifest = std::fs::read_to_string(copy.join("fixture.toml")).unwrap();
    let set = "\n[[gains]]\nname = \"k1-alone\"\ncaption = \"K1 = 0.3, every other gain the original's\"\nk1 = 0.3\n";
    std::fs::write(copy.join("fixture.toml"), manifest + set).unwrap();
    let (code, stdout, stderr) = output(&[
        "check",
        "--fixtures",
        copy.to_str().unwrap(),
        "--no-plots",
        "--report",
        dir.path().join("report").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("0 disagree"), "{stdout}");
}

/// A fixture's `coverage` is the share of the records every comparison on it must cover: a
/// fast vehicle's mission (a fixture's, its rates ×40 and speed ×12), where rounding alone
/// decides the attitude after a while, fails `check` under the default (every record) with
/// each short comparison named, and passes when its manifest says how much it covers.
#[test]
fn a_fixture_covered_less_than_its_manifest_says_fails_check() {
    use sans_oracle::io::mission::{write_records, Format};
    let (path, manifest) = common::fixture_with_fewest_gain_sets();
    let dir = tempfile::tempdir().unwrap();
    let fixtures = dir.path().join("fixtures");
    common::copy_tree(path.parent().unwrap(), &fixtures.join("as-shipped"));
    let fast = fixtures.join("fast");
    common::copy_tree(path.parent().unwrap(), &fast);
    let mission = common::fast_vehicle(mission_of(&path, &manifest));
    let mut text = vec![];
    write_records(Format::Dat, &mission.records, &mut text).unwrap();
    std::fs::write(
        manifest.mission_path(&fast.join("fixture.toml")).unwrap(),
        text,
    )
    .unwrap();
    let toml = std::fs::read_to_string(fast.join("fixture.toml")).unwrap();
    let renamed = toml.replacen(
        &format!("name = \"{}\"", manifest.name),
        "name = \"fast\"",
        1,
    );
    let check = |manifest_text: &str| {
        std::fs::write(fast.join("fixture.toml"), manifest_text).unwrap();
        let args = [
            "check",
            "--fixtures",
            fixtures.to_str().unwrap(),
            "--no-plots",
            "--format",
            "json",
            "--report",
        ];
        let report = dir.path().join("report");
        let out = common::sans().args(args).arg(&report).output().unwrap();
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        (out.status.code(), json)
    };
    let (code, json) = check(&renamed);
    let fast_json = json["fixtures"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["name"] == "fast")
        .unwrap()
        .clone();
    let short = fast_json["short_coverage"].as_array().unwrap();
    assert_eq!(code, Some(1), "{json}");
    assert!(
        !short.is_empty() && json["disagreements"].as_u64() == Some(short.len() as u64),
        "{json}"
    );
    // Covering every record it can: the smallest share its comparisons reached.
    let pairs = std::iter::once(&fast_json["pairs"]).chain(
        fast_json["gain_sets"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|s| &s["pairs"]),
    );
    let least = pairs
        .flat_map(|p| p.as_array().unwrap())
        .map(|p| {
            p["coverage"]["compared"].as_f64().unwrap() / p["coverage"]["records"].as_f64().unwrap()
        })
        .fold(1.0, f64::min);
    assert!(least < 1.0);
    let (code, json) = check(&format!("coverage = {least}\n{renamed}"));
    assert_eq!(code, Some(0), "{json}");
}

/// `check` lists every negative control it ran, one by one, in its JSON and on its page:
/// which wrong filter, against which port, under which gains, and where it was rejected.
#[test]
fn check_lists_every_negative_control_in_its_json_and_on_its_page() {
    let checked = common::checked();
    assert_eq!(checked.code, Some(0), "{}", checked.stderr);
    let text = std::fs::read_to_string(checked.out.join("check.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let html = std::fs::read_to_string(checked.out.join("index.html")).unwrap();
    let section = html
        .split("<h2 id=\"controls\">")
        .nth(1)
        .expect("a section of the controls")
        .split("<h2")
        .next()
        .unwrap();
    for c in CONTROLS {
        assert!(
            section.contains(&format!(
                "<code>{}</code></td><td class=l>{}</td>",
                c.name(),
                c.describe()
            )),
            "{}: its kind explained",
            c.name()
        );
    }
    let fixtures = json["fixtures"].as_array().unwrap();
    assert!(!fixtures.is_empty());
    for f in fixtures {
        let name = f["name"].as_str().unwrap();
        let runs = f["negative_controls"].as_array().unwrap();
        assert_eq!(
            runs.len() as u64,
            f["negative_controls_run"].as_u64().unwrap(),
            "{name}"
        );
        let rejected = runs.iter().filter(|r| r["standing"] == "rejected").count();
        assert_eq!(
            rejected as u64,
            f["negative_controls_rejected"].as_u64().unwrap(),
            "{name}"
        );
        for r in runs {
            let control =
                sans_oracle::judge::negative::Control::parse(r["control"].as_str().unwrap())
                    .unwrap_or_else(|| panic!("{name}: {r}"));
            assert_eq!(r["description"], control.describe(), "{name}");
            if let Some(at) = r.get("rejected_at").filter(|a| !a.is_null()) {
                assert_eq!(r["standing"], "rejected", "{name}: {r}");
                assert!(r["worst_ratio"].as_f64().unwrap() > 1.0, "{name}: {r}");
                assert!(
                    at["record"].is_u64() && at["column"].is_string(),
                    "{name}: {r}"
                );
            }
        }
        // On the index a line per fixture that counts them; on the fixture's page, a row each.
        assert!(
            section.contains(&format!(">{name}</a>: {} controls run, ", runs.len())),
            "{name}: counted on the index"
        );
        let page = std::fs::read_to_string(
            checked
                .out
                .join(sans_oracle::render::report::fixture_page(name)),
        )
        .unwrap();
        let listed = page
            .split("<h2 id=\"controls\">")
            .nth(1)
            .unwrap_or_else(|| panic!("{name}: its page lists no controls"));
        assert_eq!(
            listed.matches("<tr><td class=l>").count(),
            runs.len(),
            "{name}"
        );
    }
    // The ids on the page are explained.
    let ids = html
        .split("<h2 id=\"ids\">")
        .nth(1)
        .expect("the implementations explained");
    for (a, b, _) in must_agree_pairs() {
        for id in [a, b] {
            assert!(ids.contains(&format!("<code>{id}</code>")), "{id}");
        }
    }
}
