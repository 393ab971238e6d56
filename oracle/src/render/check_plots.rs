//! `check`'s plots of one fixture: per must-agree pair the true track with both runs, every
//! run's error, depth and roll, and the pairs' differences against their tolerances.

use std::path::{Path, PathBuf};

use anyhow::Context as _;

use crate::io::gains::GainOverrides;
use crate::io::mission::Mission;
use crate::io::states::column;
use crate::judge::check::{caption, FixtureResult};
use crate::judge::compare::feedback;
use crate::render::plots::{LineStyle, Plot, Series};

/// Writes the plots of one fixture into `dir`: per must-agree pair the true track with the
/// reference (solid) and the port (dashed) and the GPS fixes; the errors of every run; depth
/// and roll against time; the pairs' differences on a log scale with their tolerances.
pub fn write_plots(
    result: &FixtureResult,
    mission: &Mission,
    dir: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut files = vec![];
    for (kind, plot) in plots_of(result, mission) {
        let path = dir.join(format!("{}-{kind}.svg", result.name));
        crate::render::plots::draw(&path, &plot)?;
        files.push(path);
    }
    Ok(files)
}

/// The kind of the track plot of the pair whose port is `a` (its file `NAME-KIND.svg`).
pub fn track_kind(a: &str) -> String {
    format!("track-{}", a.replace(':', "_"))
}

/// Every plot file [`write_plots`] writes for `result`, in the order they are shown.
pub fn plot_files(result: &FixtureResult) -> Vec<String> {
    let tracks = result.pairs.iter().map(|p| track_kind(&p.a));
    let kinds = tracks.chain(["error", "depth", "roll", "divergence"].map(String::from));
    kinds.map(|kind| format!("{}-{kind}.svg", result.name)).collect()
}

/// The plots [`write_plots`] draws, each with the kind that names its file, in order.
fn plots_of<'a>(result: &'a FixtureResult, mission: &Mission) -> Vec<(String, Plot<'a>)> {
    let spans = crate::render::plots::surfaced_spans(
        &mission.records.iter().filter(|r| r.gps_fix()).map(|r| r.time()).collect::<Vec<_>>(),
    );
    let mut plots = track_plots(result, mission);
    plots.push(("error".to_string(), error_plot(result, mission, &spans)));
    for (what, f, unit) in [
        ("depth", crate::io::mission::field::DEPTH, "depth (ft)"),
        ("roll", crate::io::mission::field::ROLL, "roll (rad)"),
    ] {
        let points = mission.records.iter().map(|r| (r.time(), r.wide[f])).collect();
        let plot = Plot {
            spans: spans.clone(),
            ..Plot::new(
                format!("{}: {what} of the mission against time", result.name),
                "time (s)",
                unit,
                vec![(Series { name: what, points }, LineStyle::Solid)],
            )
        };
        plots.push((what.to_string(), plot));
    }
    let divergence = Plot::new(
        format!("{}: each pair's difference (solid) and its tolerance (dashed)", result.name),
        "time (s)",
        "difference (ft, log scale)",
        divergences(result, mission),
    );
    plots.push(("divergence".to_string(), Plot { log_y: true, spans, paired: true, ..divergence }));
    plots
}

/// Per pair, the true track with the second side (solid) and the first (dashed) and the GPS
/// fixes; named `track-{first}`.
fn track_plots<'a>(result: &'a FixtureResult, mission: &Mission) -> Vec<(String, Plot<'a>)> {
    let truth: Vec<(f64, f64)> =
        result.truth.positions.iter().flatten().map(|(n, e)| (*e, *n)).collect();
    let track = |id: &str| -> Vec<(f64, f64)> {
        result
            .run(id)
            .states
            .rows
            .iter()
            .filter_map(|r| Some((r.values[column::EAST]?, r.values[column::NORTH]?)))
            .collect()
    };
    let mut out = vec![];
    for p in &result.pairs {
        let (a, b) = (track(&p.a), track(&p.b));
        let note = twin_note(&p.a, &a, &p.b, &b);
        let series = vec![
            (Series { name: "true", points: truth.clone() }, LineStyle::Solid),
            (Series { name: &p.b, points: b }, LineStyle::Solid),
            (Series { name: &p.a, points: a }, LineStyle::Dashed),
        ];
        let plot = Plot::new(
            format!("{} — {}", caption(&p.a), result.name),
            "east (ft)",
            "north (ft)",
            series,
        );
        let markers = period_starts(mission);
        out.push((
            track_kind(&p.a),
            Plot {
                equal_axes: true,
                markers,
                markers_label: "first GPS fix of a period",
                start_and_direction: true,
                note,
                ..plot
            },
        ));
    }
    out
}

/// Where each period of GPS fixes starts (a fix more than 1.5 s after the last): one marker
/// per period, where 1-Hz fixes would draw a thick smear.
fn period_starts(mission: &Mission) -> Vec<(f64, f64)> {
    let fixes: Vec<&crate::io::mission::MissionRecord> =
        mission.records.iter().filter(|r| r.gps_fix()).collect();
    let spans =
        crate::render::plots::surfaced_spans(&fixes.iter().map(|r| r.time()).collect::<Vec<_>>());
    let starts = spans.iter().filter_map(|span| fixes.iter().find(|r| r.time() == span.0));
    starts
        .map(|r| {
            (r.wide[crate::io::mission::field::EAST], r.wide[crate::io::mission::field::NORTH])
        })
        .collect()
}

/// Says when the dashed track lies on its solid twin (at most 2 px of a 1200-px plot of the
/// track apart), so that a reader does not look for a line that is underneath.
fn twin_note(a_id: &str, a: &[(f64, f64)], b_id: &str, b: &[(f64, f64)]) -> String {
    let apart = a.iter().zip(b).map(|(p, q)| (p.0 - q.0).hypot(p.1 - q.1)).fold(0.0, f64::max);
    let extent = b.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max)
        - b.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let span = extent.max(
        b.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max)
            - b.iter().map(|p| p.1).fold(f64::INFINITY, f64::min),
    );
    let feet = if apart < 0.01 { format!("{apart:.1e}") } else { format!("{apart:.2}") };
    if apart <= 2.0 * span / 1200.0 && a.len() == b.len() {
        format!("{a_id} (dashed) lies on {b_id}: at most {feet} ft apart")
    } else {
        format!("{a_id} and {b_id}: at most {feet} ft apart")
    }
}

/// Every run's horizontal error against the truth: each pair's second side (solid) then its
/// first (dashed, on top), in the pair's colour.
fn error_plot<'a>(result: &'a FixtureResult, mission: &Mission, spans: &[(f64, f64)]) -> Plot<'a> {
    let times: Vec<f64> = mission.records.iter().map(|r| r.time()).collect();
    let error_of = |id: &'a str| {
        let m =
            &result.runs.iter().find(|r| r.0 == id).unwrap_or_else(|| panic!("{id} did not run")).2;
        Series {
            name: id,
            points: times
                .iter()
                .copied()
                .zip(m.error.iter().copied())
                .filter_map(|(t, e)| Some((t, e?)))
                .collect(),
        }
    };
    let errors = result
        .pairs
        .iter()
        .flat_map(|p| [(error_of(&p.b), LineStyle::Solid), (error_of(&p.a), LineStyle::Dashed)])
        .collect();
    let plot = Plot::new(
        format!("{}: horizontal position error against the truth", result.name),
        "time (s)",
        "error (ft)",
        errors,
    );
    let note = "Each dashed line is drawn over its solid twin (the same colour); where the pair agrees it hides the twin.".to_string();
    Plot { spans: spans.to_vec(), paired: true, note, ..plot }
}

/// Each pair's horizontal position difference and the tolerance it was held to, row by row.
fn divergences<'a>(
    result: &'a FixtureResult,
    mission: &Mission,
) -> Vec<(Series<'a>, crate::render::plots::LineStyle)> {
    use crate::render::plots::LineStyle;
    let get = |id: &str| result.run(id);
    let mut out = vec![];
    for (p, shadow) in result.pairs.iter().zip(&result.shadows) {
        let (a, b) = (get(&p.a), get(&p.b));
        let mut tolerances = crate::judge::compare::tolerances_of(
            p.class,
            feedback(&GainOverrides::default(), &p.a, &p.b),
            shadow.as_ref(),
        );
        let (mut difference, mut tolerance) = (vec![], vec![]);
        for (row, ((x, y), record)) in
            a.states.rows.iter().zip(&b.states.rows).zip(&mission.records).enumerate()
        {
            let t = tolerances.next_of(row, x, record);
            if let (Some(tn), Some(te)) = (t[column::NORTH], t[column::EAST]) {
                tolerance.push((x.time(), tn.hypot(te)));
            }
            if let (Some(xn), Some(yn), Some(xe), Some(ye)) = (
                x.values[column::NORTH],
                y.values[column::NORTH],
                x.values[column::EAST],
                y.values[column::EAST],
            ) {
                difference.push((x.time(), (xn - yn).hypot(xe - ye)));
            }
        }
        out.push((Series { name: p.a.as_str(), points: difference }, LineStyle::Solid));
        out.push((Series { name: "  its tolerance", points: tolerance }, LineStyle::Dashed));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::judge::check::tests::checked;
    use crate::judge::shadow::Shadow;
    use crate::render::plots::LineStyle;

    /// The surfaced spans and, one per span, the first fix's (east, north): a track's markers.
    type Points = Vec<(f64, f64)>;

    fn surfaced(m: &Mission) -> (Points, Points) {
        use crate::io::mission::field::{EAST, NORTH};
        let fix_records: Vec<&crate::io::mission::MissionRecord> =
            m.records.iter().filter(|r| r.gps_fix()).collect();
        let spans = crate::render::plots::surfaced_spans(
            &fix_records.iter().map(|r| r.time()).collect::<Vec<_>>(),
        );
        assert!(!spans.is_empty());
        let fixes = spans
            .iter()
            .map(|s| fix_records.iter().find(|r| r.time() == s.0).unwrap())
            .map(|r| (r.wide[EAST], r.wide[NORTH]))
            .collect();
        (spans, fixes)
    }

    fn names_and_styles(plot: &Plot) -> Vec<(String, LineStyle)> {
        plot.series.iter().map(|(s, style)| (s.name.to_string(), *style)).collect()
    }

    /// The plots, in order: one track per pair (truth, the reference solid, the port dashed
    /// over it, the first fix of each period marked, start and direction), then error, depth,
    /// roll and divergence.
    fn kinds(result: &FixtureResult) -> Vec<String> {
        let mut kinds: Vec<String> =
            result.pairs.iter().map(|p| format!("track-{}", p.a.replace(':', "_"))).collect();
        kinds.extend(["error", "depth", "roll", "divergence"].map(String::from));
        kinds
    }

    /// Every track plot shows the truth, the pair's reference solid and its port dashed over
    /// it, one marker per fix period, and its start and direction.
    #[test]
    fn every_track_shows_the_truth_and_its_pair() {
        let (m, result) = checked();
        let plots = plots_of(&result, &m);
        assert_eq!(plots.iter().map(|p| p.0.clone()).collect::<Vec<_>>(), kinds(&result));
        let (_, fixes) = surfaced(&m);
        let truth: Vec<(f64, f64)> =
            result.truth.positions.iter().flatten().map(|(n, e)| (*e, *n)).collect();
        let track = |id: &str| -> Vec<(f64, f64)> {
            result
                .run(id)
                .states
                .rows
                .iter()
                .map(|r| (r.values[column::EAST].unwrap(), r.values[column::NORTH].unwrap()))
                .collect()
        };
        let names_and_styles = |plot: &Plot| {
            plot.series.iter().map(|(s, style)| (s.name.to_string(), *style)).collect::<Vec<_>>()
        };
        for (pair, (_, plot)) in result.pairs.iter().zip(&plots) {
            assert!(
                plot.equal_axes && !plot.log_y && !plot.paired && plot.spans.is_empty(),
                "{}",
                pair.a
            );
            assert_eq!(
                (plot.markers.clone(), plot.markers_label),
                (fixes.clone(), "first GPS fix of a period")
            );
            assert!(
                plot.start_and_direction
                    && plot.note.contains(&pair.a)
                    && plot.note.contains(&pair.b),
                "{}",
                plot.note
            );
            assert_eq!(
                names_and_styles(plot),
                [
                    ("true".to_string(), LineStyle::Solid),
                    (pair.b.clone(), LineStyle::Solid),
                    (pair.a.clone(), LineStyle::Dashed)
                ]
            );
            assert_eq!(
                [&plot.series[0].0.points, &plot.series[1].0.points, &plot.series[2].0.points],
                [&truth, &track(&pair.b), &track(&pair.a)]
            );
            assert!(
                plot.title.starts_with(&caption(&pair.a)) && plot.title.ends_with("tiny"),
                "{}",
                plot.title
            );
        }
    }

    /// The error, depth, roll and divergence plots: the series their titles name, the surfaced
    /// spans shaded, the divergence on a log scale.
    #[test]
    fn every_time_plot_shows_what_its_title_says() {
        let (m, result) = checked();
        let plots = plots_of(&result, &m);
        let (spans, _) = surfaced(&m);
        let by_kind = |kind: &str| &plots.iter().find(|p| p.0 == kind).unwrap().1;
        let error = by_kind("error");
        assert!(error.paired && !error.log_y && error.spans == spans);
        let expected: Vec<(String, LineStyle)> = result
            .pairs
            .iter()
            .flat_map(|p| [(p.b.clone(), LineStyle::Solid), (p.a.clone(), LineStyle::Dashed)])
            .collect();
        assert_eq!(names_and_styles(error), expected);
        for (series, _) in &error.series {
            let metrics = &result.runs.iter().find(|r| r.0 == series.name).unwrap().2;
            let points: Vec<(f64, f64)> = m
                .records
                .iter()
                .zip(&metrics.error)
                .filter_map(|(r, e)| Some((r.time(), (*e)?)))
                .collect();
            assert!(!points.is_empty());
            assert_eq!(series.points, points, "{}", series.name);
        }
        for (kind, field) in
            [("depth", crate::io::mission::field::DEPTH), ("roll", crate::io::mission::field::ROLL)]
        {
            let plot = by_kind(kind);
            assert!(plot.spans == spans && !plot.log_y && !plot.paired, "{kind}");
            assert_eq!(plot.series.len(), 1);
            assert_eq!(
                plot.series[0].0.points,
                m.records.iter().map(|r| (r.time(), r.wide[field])).collect::<Vec<_>>(),
                "{kind}"
            );
        }
        let divergence = by_kind("divergence");
        assert!(divergence.log_y && divergence.paired && divergence.spans == spans);
        assert_eq!(divergence.series.len(), 2 * result.pairs.len());
    }

    /// Each plot is drawn into its own file, named by the fixture and the plot's kind.
    #[test]
    fn every_plot_is_drawn_into_its_own_file() {
        let (m, result) = checked();
        let kinds = kinds(&result);
        let dir = tempfile::tempdir().unwrap();
        let files = write_plots(&result, &m, dir.path()).unwrap();
        assert_eq!(
            files,
            kinds.iter().map(|k| dir.path().join(format!("tiny-{k}.svg"))).collect::<Vec<_>>()
        );
        assert!(files.iter().all(|f| std::fs::read_to_string(f).unwrap().contains("<svg")));
        assert!(files.iter().all(|f| std::fs::read_to_string(f).unwrap().contains("<svg")));
    }

    #[test]
    fn twins_are_said_to_coincide_only_when_they_do() {
        let b: Vec<(f64, f64)> = (0..=600).map(|k| (k as f64, 0.0)).collect();
        let near: Vec<(f64, f64)> = b.iter().map(|p| (p.0, p.1 + 0.5)).collect();
        let far: Vec<(f64, f64)> = b.iter().map(|p| (p.0, p.1 + 5.0)).collect();
        assert_eq!(
            twin_note("a", &near, "b", &b),
            "a (dashed) lies on b: at most 0.50 ft apart",
            "2 px of 600 ft is 1 ft"
        );
        assert_eq!(twin_note("a", &far, "b", &b), "a and b: at most 5.00 ft apart");
        assert_eq!(twin_note("a", &b, "b", &b), "a (dashed) lies on b: at most 0.0e0 ft apart");
    }

    #[test]
    fn the_divergence_plot_shows_each_pairs_difference_and_its_tolerance() {
        let (m, mut result) = checked();
        // The divergence plot's data: a reference 0.3 ft north and 0.4 ft east of its port is
        // 0.5 ft apart on every row.
        let mut shifted = result.run("ref-new:lisp").clone();
        for r in &mut shifted.states.rows {
            r.values[column::NORTH] = r.values[column::NORTH].map(|v| v + 0.3);
            r.values[column::EAST] = r.values[column::EAST].map(|v| v + 0.4);
        }
        let original = result.runs.clone();
        result.runs.iter_mut().find(|r| r.0 == "ref-new:lisp").unwrap().1 = shifted;
        let lines = divergences(&result, &m);
        let k = lines.iter().position(|(s, _)| s.name == "lisp-new").unwrap();
        let (difference, tolerance) = (&lines[k].0, &lines[k + 1].0);
        assert!(
            !difference.points.is_empty()
                && difference.points.iter().all(|p| (p.1 - 0.5).abs() < 1e-9),
            "{:?}",
            &difference.points[..3]
        );
        // The tolerance line is the pair's own (the new variant's), row by row.
        let k = result.pairs.iter().position(|p| p.a == "lisp-new").unwrap();
        let shadow = Shadow::of_pair(
            "lisp-new",
            "ref-new:lisp",
            result.pairs[k].class,
            &GainOverrides::default(),
            &m,
        );
        assert!(shadow.is_some() && result.shadows[k] == shadow, "the pair's own shadow");
        let mut replay = crate::judge::compare::tolerances_of(
            result.pairs[k].class,
            feedback(&GainOverrides::default(), "lisp-new", "ref-new:lisp"),
            shadow.as_ref(),
        );
        for (k, ((row, record), (_, t))) in result
            .run("lisp-new")
            .states
            .rows
            .iter()
            .zip(&m.records)
            .zip(&tolerance.points)
            .enumerate()
        {
            let r = replay.next_of(k, row, record);
            assert_eq!(*t, r[column::NORTH].unwrap().hypot(r[column::EAST].unwrap()));
        }
        drop(lines);
        result.runs = original;
    }
}
