//! The long run of TOLERANCES.md, "Unseen missions": `cargo run --release --example
//! unseen_missions -- CASES [FIRST_SEED]` draws CASES thesis-scale cases
//! (`sans_oracle::studies::unseen`), compares every must-agree pair on each, injects the two
//! small north errors, and prints by pair the distribution of observed/tolerance, of the
//! largest tolerances and of tolerance/observed, and how often each injected error was
//! rejected. It exits 1 if a correct pair disagreed anywhere.

use rayon::prelude::*;
use sans_oracle::judge::compare::Check;
use sans_oracle::studies::unseen::{judge, Case, Judged};

fn quantiles(mut v: Vec<f64>) -> String {
    if v.is_empty() {
        return "-".into();
    }
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    format!("{:.3e} {:.3e} {:.3e} {:.3e}", q(0.5), q(0.9), q(0.99), q(1.0))
}

fn main() {
    let args: Vec<u64> = std::env::args().skip(1).map(|a| a.parse().expect("a count")).collect();
    let (count, first) = (args.first().copied().unwrap_or(100), args.get(1).copied().unwrap_or(0));
    let judged: Vec<(Case, Vec<Judged>)> = (first..first + count)
        .into_par_iter()
        .map(|seed| {
            let case = Case::draw(seed);
            let judged = judge(&case).expect("the case runs");
            (case, judged)
        })
        .collect();
    let mut failed = false;
    println!("{count} cases from seed {first}; quantiles are median, 90 %, 99 %, max");
    for pair in 0..judged[0].1.len() {
        let rows: Vec<(&Case, &Judged)> = judged.iter().map(|(c, j)| (c, &j[pair])).collect();
        let name = format!("{} vs {}", rows[0].1.port, rows[0].1.reference);
        let of = |f: &dyn Fn(&Judged) -> f64| quantiles(rows.iter().map(|(_, j)| f(j)).collect());
        let disagree: Vec<u64> =
            rows.iter().filter(|(_, j)| j.result.disagrees()).map(|(c, _)| c.seed).collect();
        let undecidable = rows.iter().filter(|(_, j)| j.result.undecidable()).count();
        let rate = |f: &dyn Fn(&Judged) -> Option<bool>| {
            let v: Vec<bool> = rows.iter().filter_map(|(_, j)| f(j)).collect();
            format!("{}/{}", v.iter().filter(|r| **r).count(), v.len())
        };
        println!("{name}: {} disagree {disagree:?}, {undecidable} undecidable", disagree.len());
        println!("  observed/tolerance       {}", of(&|j| j.result.worst_ratio));
        println!("  largest position, ft     {}", of(&|j| j.result.largest_tolerance.position));
        println!("  largest velocity, ft/s   {}", of(&|j| j.result.largest_tolerance.velocity));
        println!("  largest current, ft/s    {}", of(&|j| j.result.largest_tolerance.current));
        println!("  largest attitude, rad    {}", of(&|j| j.result.largest_tolerance.attitude));
        let tight: Vec<f64> = rows
            .iter()
            .filter(|(_, j)| j.result.max_position > 0.0)
            .map(|(_, j)| j.result.largest_tolerance.position / j.result.max_position)
            .collect();
        println!("  position tol/observed    {}", quantiles(tight));
        let steps = |f: &dyn Fn(&sans_oracle::judge::compare::step::StepCheck) -> f64| {
            quantiles(rows.iter().filter_map(|(_, j)| j.result.steps.as_ref().map(f)).collect())
        };
        println!("  step check: observed/tolerance {}", steps(&|s| s.worst_ratio));
        println!("  step check: largest position, ft     {}", steps(&|s| s.largest.position));
        let widest = rows
            .iter()
            .filter_map(|(c, j)| Some((c.seed, j.result.steps.as_ref()?.largest.position)))
            .max_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((seed, _)) = widest {
            println!("    (the widest on seed {seed})");
        }
        println!("  step check: largest velocity, ft/s   {}", steps(&|s| s.largest.velocity));
        println!("  step check: largest current, ft/s    {}", steps(&|s| s.largest.current));
        println!("  step check: largest attitude, rad    {}", steps(&|s| s.largest.attitude));
        let by_trajectory = |f: &dyn Fn(&Judged) -> Option<Check>| {
            rows.iter().filter(|(_, j)| f(j) == Some(Check::Trajectory)).count()
        };
        println!(
            "  of which by the trajectory alone: {} and {}",
            by_trajectory(&|j| j.last_deep_by),
            by_trajectory(&|j| j.late_dive_by)
        );
        println!(
            "  rejected: +0.1 ft last deep record {}, +0.01 ft 75 % into the last dive {}",
            rate(&|j| j.last_deep_rejected),
            rate(&|j| j.late_dive_rejected)
        );
        let missed: Vec<u64> = rows
            .iter()
            .filter(|(_, j)| j.last_deep_rejected == Some(false))
            .map(|(c, _)| c.seed)
            .collect();
        if !missed.is_empty() {
            println!("  +0.1 ft on the last deep record passed on seeds {missed:?}");
        }
        failed |= !disagree.is_empty();
    }
    std::process::exit(failed as i32);
}
