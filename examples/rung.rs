use sans_oracle::{gains::Gains, mission::read_mission, ladder::ladder};
fn main() {
    let m = read_mission(std::path::Path::new("fixtures/thesis/calm-noisy/mission.dat")).unwrap();
    for r in ladder(&m, &Gains::default(), sans_reference::Variant::New).unwrap() {
        if let Some(c) = r.comparison { println!("{} {:?} rows {} maxpos {} max {:?}", r.label, c.outcome, c.rows, c.max_position, &c.max[1..3]); }
    }
}
