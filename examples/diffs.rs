use sans_oracle::{gains::Gains, implementations::{lookup, RunOptions}, mission::read_mission, states::COLUMNS};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let m = read_mission(std::path::Path::new(&args[1])).unwrap();
    let g = Gains::parse(args.get(4).map(|s| s.as_str()).unwrap_or("")).unwrap();
    let a = lookup(&args[2]).unwrap().run(&m, &g, RunOptions::default()).unwrap();
    let b = lookup(&args[3]).unwrap().run(&m, &g, RunOptions::default()).unwrap();
    println!("rows {} {} fail {:?} {:?}", a.states.rows.len(), b.states.rows.len(), a.failure, b.failure);
    let ra: Vec<_> = a.states.rows.iter().filter(|r| r.step.as_str() != "S").collect();
    let rb: Vec<_> = b.states.rows.iter().filter(|r| r.step.as_str() != "S").collect();
    for c in 1..15 { let mut mx = 0f64; let mut at = 0; for (k,(x,y)) in ra.iter().zip(&rb).enumerate() { if let (Some(p), Some(q)) = (x.values[c], y.values[c]) { let d = (p-q).abs(); if d > mx { mx = d; at = k; } } } println!("{:14} max {:.3e} at {}", COLUMNS[c], mx, at); }
}
