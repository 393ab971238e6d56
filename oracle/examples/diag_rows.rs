//! One unseen case's LISP pair row by row (TOLERANCES.md, "The current carried from a fix"):
//! `cargo run --release --example diag_rows -- SEED PORT FROM TO STEP` prints every STEP-th
//! row from FROM to TO of `PORT` against its reference on `studies::unseen::Case::draw(SEED)`:
//! time, north, `F` on a fix record, the step, then for north, v_north, current_north and
//! heading the pair's |difference| beside the shadow's distance (`|f32 − f64|` of the
//! reference).
use sans_oracle::implementations::RunOptions;
use sans_oracle::io::states::column;
use sans_oracle::judge::shadow::Shadow;
use sans_oracle::registry::lookup;
use sans_oracle::studies::unseen::Case;
use sans_oracle::tolerance_class::ToleranceClass;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let seed: u64 = a[1].parse().unwrap();
    let port = a[2].as_str();
    let reference = if port.ends_with("old") { "ref-old:lisp" } else { "ref-new:lisp" };
    let (from, to, step): (usize, usize, usize) =
        (a[3].parse().unwrap(), a[4].parse().unwrap(), a[5].parse().unwrap());
    let case = Case::draw(seed);
    println!("gains {:?} kb {} c0 {:?}", case.gains, case.kb, case.initial_current);
    let mission = case.mission().unwrap();
    let gains = case.gains(port);
    let run = |id: &str| lookup(id).unwrap().run(&mission, &gains, RunOptions::default()).unwrap();
    let (p, r) = (run(port), run(reference));
    let s = Shadow::of_pair(port, reference, ToleranceClass::Single, &gains, &mission).unwrap();
    let cols = [column::NORTH, column::V_NORTH, column::CURRENT_NORTH, column::HEADING];
    for row in (from..to.min(r.states.rows.len())).step_by(step) {
        let v =
            |x: &sans_oracle::implementations::Run, c: usize| x.states.rows[row].values[c].unwrap();
        let mut line = format!(
            "{row:5} t {:8.3} N {:9.3} {} {:?}",
            v(&r, column::TIME),
            v(&r, column::NORTH),
            if mission.records[row].gps_fix() { "F" } else { " " },
            r.states.rows[row].step
        );
        for c in cols {
            line += &format!(
                " | {:8.1e} {:8.1e}",
                (v(&p, c) - v(&r, c)).abs(),
                s.at(row).unwrap()[c].unwrap()
            );
        }
        println!("{line}");
    }
}
