//! Free swimming (`motion.free`, issue 15): the forward speed follows from the net
//! streamwise force. Each check compares the free run with something it does not impose:
//! the settled mean force, an imposed-speed run at the speed reached, a run from another
//! starting speed, and the momentum balance of every step.

use std::sync::OnceLock;
use undulate::case::Case;
use undulate::record::StepRecord;
use undulate::sim::run_collect;

/// Steps in a period of the eel (`time.steps_per_period`).
const PERIOD: usize = 100;

fn run(overrides: &[&str]) -> Vec<StepRecord> {
    let sets: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    run_collect(&Case::load("eel-free", &sets).unwrap()).unwrap()
}

/// `eel-free` as built in: from rest, 8 periods.
fn from_rest() -> &'static [StepRecord] {
    static RUN: OnceLock<Vec<StepRecord>> = OnceLock::new();
    RUN.get_or_init(|| run(&[]))
}

fn last_period(recs: &[StepRecord]) -> &[StepRecord] {
    &recs[recs.len() - PERIOD..]
}

fn mean(recs: &[StepRecord], f: impl Fn(&StepRecord) -> f64) -> f64 {
    recs.iter().map(f).sum::<f64>() / recs.len() as f64
}

/// The self-propelled speed: the mean speed over the last period.
fn reached(recs: &[StepRecord]) -> f64 {
    recs.last().unwrap().swim.as_ref().unwrap().mean_speed
}

fn assert_balanced(recs: &[StepRecord], what: &str) {
    let worst = recs
        .iter()
        .map(|r| {
            let r = &r.recoil;
            r.residual_x
                .abs()
                .max(r.residual_z.abs())
                .max(r.residual_moment.abs())
        })
        .fold(0.0, f64::max);
    eprintln!("{what}: largest momentum residual {worst:.3e}");
    assert!(recs.iter().all(|r| r.recoil.active), "{what}");
    assert!(worst < 1e-9, "{what}: residual {worst:.3e}");
}

/// At the reached speed the mean net streamwise force over a period (thrust from pressure
/// and suction minus skin friction) is below 1e-3 of the period's peak thrust: the body no
/// longer accelerates (measured: 1.1e-4 after 8 periods; after 4 periods from rest, 1.5e-3,
/// and after 2, 3.5e-2: the check fails on a run that has not settled).
#[test]
fn the_net_force_vanishes_at_the_reached_speed() {
    let recs = from_rest();
    let window = last_period(recs);
    let net = mean(window, |r| r.loads.thrust - r.loads.drag_x);
    let peak = window.iter().map(|r| r.loads.thrust).fold(0.0, f64::max);
    eprintln!(
        "eel-free: U = {:.6}, mean net force {net:.3e}, peak thrust {peak:.5}, ratio {:.2e}",
        reached(recs),
        net.abs() / peak
    );
    assert!(net.abs() < 1e-3 * peak, "net {net:e}, peak {peak:e}");
    assert_balanced(recs, "from rest");
}

/// A run at the reached speed imposed as the frame's speed (same fluid: Re scales with the
/// speed) has mean thrust equal to mean skin friction within 1 %. The frame is Section 5.6's,
/// moving at the imposed U with R_X a small correction (the path of `eel-recoil`), not the
/// free run's frame at rest with R_X the whole motion: two descriptions of the body's motion
/// that share no state. (With the streamwise recoil off, the speed held exactly, the thrust
/// is 4.4 % above the drag: see the report of the free-swimming branch.)
#[test]
fn an_imposed_run_at_that_speed_balances_thrust_and_drag() {
    let u = reached(from_rest());
    let imposed = run(&[
        "motion.free=false",
        &format!("motion.U={u}"),
        &format!("boundary_layer.Re={}", 3.3e4 * u),
    ]);
    assert!(
        imposed.iter().all(|r| r.swim.is_none()),
        "no /swim unless free"
    );
    let window = last_period(&imposed);
    let (thrust, drag) = (
        mean(window, |r| r.loads.thrust),
        mean(window, |r| r.loads.drag_x),
    );
    let gap = (thrust - drag).abs() / drag;
    eprintln!(
        "imposed U = {u:.6}: mean thrust {thrust:.6}, mean drag {drag:.6}, {:.3}% apart",
        100.0 * gap
    );
    assert!(gap < 0.01, "thrust {thrust}, drag {drag}");
}

/// From rest and from twice the reference speed the eel settles at the same speed within
/// 0.5 %, and every step of the faster start balances momentum too.
#[test]
fn two_starting_speeds_reach_the_same_speed() {
    let fast = run(&["motion.U0=2.0"]);
    let (a, b) = (reached(from_rest()), reached(&fast));
    let gap = (a - b).abs() / a;
    eprintln!(
        "from rest U = {a:.6}, from U0 = 2: U = {b:.6}, {:.4}% apart",
        100.0 * gap
    );
    assert!(gap < 0.005, "{a} against {b}");
    assert_balanced(&fast, "from U0 = 2");
}

/// A free case that cannot be solved as one is refused, naming what it needs.
#[test]
fn free_swimming_needs_the_full_recoil_from_the_start() {
    for set in [
        "recoil.streamwise=false",
        "recoil.t_r_over_T=1",
        "body.M_b=0",
    ] {
        let e = Case::load("eel-free", &[set.to_string()]).unwrap_err();
        assert!(e.0.contains("motion.free"), "{set}: {e}");
    }
    let e = Case::load("eel-recoil", &["motion.U0=0.5".to_string()]).unwrap_err();
    assert!(e.0.contains("motion.U0"), "{e}");
}

/// The run summary's Strouhal number and cost of transport: a run of one period has no whole
/// period after its first step, so it says so instead of printing zeros (it printed
/// "Strouhal number 0.0000, cost of transport 0.0000"); a run of 1.5 periods prints both.
#[test]
fn the_summary_gives_strouhal_and_cost_of_transport_only_over_a_whole_period() {
    let summary = |periods: &str| {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("free.mcap");
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_undulate"))
            .args([
                "run",
                "eel-free",
                "--set",
                &format!("time.periods={periods}"),
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        let line = text.lines().find(|l| l.starts_with("free swimming:"));
        line.expect("a free-swimming line").to_string()
    };
    let one = summary("1");
    assert!(one.contains("none yet") && !one.contains("0.0000"), "{one}");
    let more = summary("1.5");
    let st: f64 = more
        .split("Strouhal number ")
        .nth(1)
        .and_then(|s| s.split(',').next())
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or_else(|| panic!("{more}"));
    assert!(st > 0.0 && more.contains("cost of transport"), "{more}");
}
