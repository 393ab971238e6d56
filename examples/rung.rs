use sans_oracle::{gains::Gains, mission::read_mission, implementations::*, negative::*, compare::*};
fn main() {
    let m = read_mission(std::path::Path::new("fixtures/thesis/calm-noisy/mission.dat")).unwrap();
    let g = Gains::default();
    let port = lookup("lisp-new").unwrap().run(&m, &g, RunOptions::default()).unwrap();
    for (c, r) in run_controls("lisp-new", &port, &m, &g, context(&m, &g)).unwrap() { println!("{:?} {:?} {} {}", c, r.outcome, r.rows, r.max_position); }
    let w = Wrong::new(Control::Fault(sans_reference::Fault::GravitySignFlipped), sans_reference::Variant::New, sans_reference::Profile::Lisp);
    let run = w.run(&m, &g, RunOptions::default()).unwrap();
    println!("{:?} {}", run.failure, run.states.rows.len());
}
