//! Prints the pitch-heave pressure jump against Johnson's at the quarter period.
//! `cargo run --release --example dp_compare -- [KEY=VALUE ...]`
use undulate::case::{Case, Motion};
use undulate::validate::theory::PitchHeaveTheory;
fn main() {
    let set: Vec<String> = std::env::args().skip(1).collect();
    let case = Case::load("pitch-heave", &set).unwrap();
    let Motion::PitchHeave { speed, heave, pitch, b, omega } = case.motion else { panic!() };
    let th = PitchHeaveTheory::new(1.0, speed, heave, pitch, b, omega);
    let recs = undulate::sim::run_collect(&case).unwrap();
    let per = (2.0 * std::f64::consts::PI / omega / case.timing().unwrap().0).round() as usize;
    let q: usize = std::env::var("Q").map(|v| v.parse().unwrap()).unwrap_or(2);
    let r = &recs[recs.len() - per + q * per / 8 - 1];
    println!("t = {}", r.t());
    let n = r.loads.sc.len();
    for (j, (&s, &dp)) in r.loads.sc.iter().zip(&r.loads.dp).enumerate() {
        if j % 2 == 0 || j + 3 > n { println!("{s:.4} {dp:.5} {:.5}", th.dp(s, r.t())); }
    }
}
