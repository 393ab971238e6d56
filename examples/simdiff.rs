use sans_oracle::{segments::thesis_trajectory, simulate::{sim_lisp, sim_ref, Current, ThesisNoise}};
fn main() {
    let t = thesis_trajectory();
    let a = sim_lisp(&t, &Current::thesis_calm(), ThesisNoise::None, 0).unwrap();
    let b = sim_ref(&t, &Current::thesis_calm(), &Default::default(), sans_reference::simulator::Clock::LispSingleSum).unwrap();
    println!("{} {}", a.records.len(), b.records.len());
    for f in 0..16 { let mut mx = 0f64; let mut at=0; for (k,(x,y)) in a.records.iter().zip(&b.records).enumerate() { let d = (x.wide[f]-y.wide[f]).abs(); if d>mx {mx=d; at=k;} } println!("{f} {mx:.3e} at {at}"); }
}
