//! `sans reproduce`'s figures: Appendix A's A-1 … A-40 as the thesis drew them, and the
//! noisy figures over every seed (the error's band against time, box plots against K).

use std::path::Path;

use anyhow::Context as _;

use crate::implementations::Run;
use crate::io::mission::{field, Mission};
use crate::io::states::column;
use crate::render::plots::{line_plot, Series};
use crate::studies::appendix_a::{
    mission, seed_errors, ErrorBands, Figure, NoiseStudy, FIGURES, NOISY_KS, NOISY_PORTS,
};

/// `A-N-seeds.svg` for A-31 … A-40 (the error against time over the seeds) and
/// `surfacing-<port>.svg` (the error before each surfacing against K, as box plots).
pub fn distribution_figures(
    dir: &Path,
    noisy: &NoiseStudy,
    bands: &ErrorBands,
    seeds: usize,
) -> anyhow::Result<()> {
    let m = mission(1.0, true, 0)?;
    let fixes: Vec<f64> = m.records.iter().filter(|r| r.gps_fix()).map(|r| r.time()).collect();
    for (((id, k), _), band) in noisy.iter().zip(bands) {
        let fig = FIGURES
            .iter()
            .find(|f| f.noise && f.implementation == *id && f.gains[0] == *k)
            .expect("every noisy setting is a figure");
        let name = format!("median, 5–95 % of {seeds} seeds");
        let title =
            format!("Figure {} over {seeds} seeds: position error, {id}, K1 = K2 = {k}", fig.id);
        crate::render::plots::band_plot(
            &dir.join(format!("{}-seeds.svg", fig.id)),
            &title,
            "time (s)",
            "position error (ft)",
            &[crate::render::plots::Band { name: &name, points: band.clone() }],
            crate::render::plots::surfaced_spans(&fixes),
        )?;
    }
    for id in NOISY_PORTS {
        let mut groups = vec![];
        for p in 0..2 {
            for k in NOISY_KS {
                groups.push((format!("s{} K={k}", p + 1), seed_errors(noisy, id, k, p)));
            }
        }
        let title = format!(
            "{id}: error before the 1st (s1) and 2nd (s2) surfacing against K1 = K2, {seeds} seeds (box 25–75 %, whiskers 5–95 %)"
        );
        crate::render::plots::box_plot(
            &dir.join(format!("surfacing-{id}.svg")),
            &title,
            "surfacing and K1 = K2",
            "error (ft)",
            &groups,
        )?;
    }
    Ok(())
}

/// A-1 … A-4: the mission's track (both currents), depth and roll.
pub fn mission_figures(dir: &Path) -> anyhow::Result<()> {
    for (id, east) in [("A-1", 1.0), ("A-2", 5.0)] {
        let m = mission(east, false, 0)?;
        let track: Vec<(f64, f64)> =
            m.records.iter().map(|r| (r.wide[field::EAST], r.wide[field::NORTH])).collect();
        line_plot(
            &dir.join(format!("{id}.svg")),
            &format!("Figure {id}: Plot of test mission, current set to 0.5 north, {east:.1} east"),
            "east (ft)",
            "north (ft)",
            &[Series { name: "track", points: track }],
            true,
        )?;
    }
    let m = mission(1.0, false, 0)?;
    let against_time = |i: usize, sign: f64| {
        m.records.iter().map(|r| (r.time(), sign * r.wide[i])).collect::<Vec<_>>()
    };
    line_plot(
        &dir.join("A-3.svg"),
        "Figure A-3: Depth profile of test mission, depth plotted as positive number",
        "time (s)",
        "depth (ft)",
        &[Series { name: "depth", points: against_time(field::DEPTH, 1.0) }],
        false,
    )?;
    line_plot(
        &dir.join("A-4.svg"),
        "Figure A-4: Plot of the test mission, roll attitude, angle in radians, time in seconds",
        "time (s)",
        "roll (rad)",
        &[Series { name: "roll", points: against_time(field::ROLL, 1.0) }],
        false,
    )?;
    Ok(())
}

/// A-5 … A-40: the true against the estimated track.
pub fn track_figure(dir: &Path, fig: &Figure, m: &Mission, run: &Run) -> anyhow::Result<()> {
    let truth: Vec<(f64, f64)> =
        m.records.iter().map(|r| (r.wide[field::EAST], r.wide[field::NORTH])).collect();
    let estimate: Vec<(f64, f64)> = run
        .states
        .rows
        .iter()
        .filter_map(|r| Some((r.values[column::EAST]?, r.values[column::NORTH]?)))
        .collect();
    let title = format!("Figure {}: {}", fig.id, fig.caption());
    line_plot(
        &dir.join(format!("{}.svg", fig.id)),
        &title,
        "east (ft)",
        "north (ft)",
        &[
            Series { name: "true", points: truth },
            Series { name: fig.implementation, points: estimate },
        ],
        true,
    )
    .with_context(|| format!("figure {}", fig.id))
}
