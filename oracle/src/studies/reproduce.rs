//! `sans reproduce`'s measurements: the thesis's Appendix A run from the literal ports (each
//! figure with its caption's mission, language, variant and gains), the noise study over many
//! seeds, chapter IV's verdicts and chapter V's question. `render::reproduce_page` writes them.

use rayon::prelude::*;

use crate::implementations::Run;
use crate::io::gains::GainOverrides;
use crate::io::mission::Mission;
use crate::io::states::column;
use crate::io::truth::Truth;
use crate::studies::appendix_a::{
    figure_table, mission, surfacing_errors, Claim, ErrorBands, Figure, NoiseStudy, FIGURES,
    NOISY_KS, NOISY_PORTS,
};

/// The steps `reproduce` reports to its progress bar: the figures, the noise study's settings
/// and chapter V's grid points.
pub fn steps() -> u64 {
    (FIGURES.len()
        + NOISY_PORTS.len() * NOISY_KS.len()
        + crate::studies::chapter_five::LEVELS.len() * crate::studies::chapter_five::POINTS)
        as u64
}

/// Everything `reproduce` measures: each figure's run and surfacing errors, the noise study
/// with its error bands, the verdicts and chapter V's answer.
pub struct Reproduction {
    /// Each figure with its mission, run and surfacing errors.
    pub figures: Vec<(Figure, Mission, Run, Vec<f64>)>,
    pub noisy: NoiseStudy,
    pub bands: ErrorBands,
    pub claims: Vec<Claim>,
    pub five: Vec<crate::studies::chapter_five::LevelResult>,
}

/// Runs every figure, the noise study over `seeds` and chapter V's grid, and judges the
/// claims; `progress` advances by [`steps`].
pub fn run(seeds: &[u64], progress: &indicatif::ProgressBar) -> anyhow::Result<Reproduction> {
    progress.set_message("Appendix A's figures");
    let figures: Vec<(Figure, Mission, Run, Vec<f64>)> = FIGURES
        .par_iter()
        .map(|fig| {
            let m = mission(fig.current_east, fig.noise, 0)?;
            let (errors, run) = surfacing_errors(fig.implementation, &fig.gains(), &m)?;
            progress.inc(1);
            Ok((*fig, m, run, errors))
        })
        .collect::<anyhow::Result<_>>()?;
    progress.set_message(format!("the noise study over {} seeds", seeds.len()));
    let (noisy, bands) = noise_study(seeds, progress)?;
    let errors: Vec<(Figure, Vec<f64>)> = figures.iter().map(|f| (f.0, f.3.clone())).collect();
    let claims = crate::studies::claims::judge(&errors, &noisy, seeds.len())?;
    progress.set_message("chapter V's question");
    let five = crate::studies::chapter_five::study(seeds, progress)?;
    Ok(Reproduction { figures, noisy, bands, claims, five })
}

/// CLAIMS.md: the verdicts, chapter V's section and the figures' table.
pub fn claims_markdown(r: &Reproduction, seeds: &[u64]) -> String {
    let errors: Vec<(Figure, Vec<f64>)> = r.figures.iter().map(|f| (f.0, f.3.clone())).collect();
    format!(
        "{}{}\n## The figures\n\nEach `A-N.svg` beside this file, with the error just before each surfacing (noise-free, or seed 0 for A-31 … A-40; `A-N-seeds.svg` shows A-31 … A-40 over every seed):\n\n{}",
        crate::studies::claims::markdown(&r.claims, seeds),
        crate::studies::chapter_five::markdown(&r.five, seeds.len()),
        figure_table(&errors)
    )
}

fn noise_study(
    seeds: &[u64],
    progress: &indicatif::ProgressBar,
) -> anyhow::Result<(NoiseStudy, ErrorBands)> {
    let missions: Vec<Mission> =
        seeds.par_iter().map(|s| mission(1.0, true, *s)).collect::<anyhow::Result<_>>()?;
    let (mut out, mut bands) = (vec![], vec![]);
    for implementation in NOISY_PORTS {
        for k in NOISY_KS {
            let gains = GainOverrides::parse(&format!("k1={k},k2={k},k3=0.5,k4=0.7"))?;
            let runs: Vec<(Vec<f64>, Vec<f64>)> = missions
                .par_iter()
                .map(|m| {
                    let (errors, run) = surfacing_errors(implementation, &gains, m)?;
                    Ok((errors, position_errors(&run, m)))
                })
                .collect::<anyhow::Result<_>>()?;
            // One value per seed, NaN where the run did not reach the period: the seeds stay
            // paired across gain sets.
            let period = |p: usize| {
                runs.iter().map(|e| e.0.get(p).copied().unwrap_or(f64::NAN)).collect::<Vec<f64>>()
            };
            out.push(((implementation, k), [period(0), period(1)]));
            bands.push(band_over_seeds(
                &missions[0],
                &runs.iter().map(|r| r.1.as_slice()).collect::<Vec<_>>(),
            ));
            progress.inc(1);
        }
    }
    Ok((out, bands))
}

/// Each record's horizontal position error against the mission's truth (NaN past a stop).
fn position_errors(run: &Run, m: &Mission) -> Vec<f64> {
    let truth = Truth::mission_fields(m);
    (0..m.records.len())
        .map(|k| {
            let row =
                run.states.rows.get(k).map(|r| (r.values[column::NORTH], r.values[column::EAST]));
            match (row, truth.positions.get(k).copied().flatten()) {
                (Some((Some(n), Some(e))), Some((tn, te))) => (n - tn).hypot(e - te),
                _ => f64::NAN,
            }
        })
        .collect()
}

/// Per record, the 5 %, 50 % and 95 % of the errors over the seeds (the missions share their
/// clock: the trajectory is the same, only the noise differs).
fn band_over_seeds(m: &Mission, errors: &[&[f64]]) -> Vec<(f64, f64, f64, f64)> {
    let q = |v: &[f64], p: f64| crate::judge::compare::quantile(v, p).unwrap_or(f64::NAN);
    (0..m.records.len())
        .map(|k| {
            let at: Vec<f64> = errors.iter().filter_map(|e| e.get(k).copied()).collect();
            (
                m.records[k].time(),
                q(&at, 0.05),
                crate::studies::tune::median_with_interval(
                    &at.iter().copied().filter(|v| v.is_finite()).collect::<Vec<_>>(),
                )
                .0,
                q(&at, 0.95),
            )
        })
        .collect()
}
