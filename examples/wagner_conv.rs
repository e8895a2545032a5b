//! Wagner errors at s = 2, 5, 10 for several N (dt = l/(N U), eq 2.93).
use undulate::validate::anchors::wagner;
fn main() {
    for (n, alpha) in [10, 20, 40, 80, 160].iter().flat_map(|&n| [(n, None), (n, Some(0.001))]) {
        let e: Vec<String> = wagner(n, alpha).iter().map(|a| format!("{:+.5}", (a.computed - a.reference) / a.reference)).collect();
        println!("N={n} alpha={alpha:?}: {}", e.join(" "));
    }
}
