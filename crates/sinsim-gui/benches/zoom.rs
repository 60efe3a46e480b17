//! What the window waits for when zoomed in: the stretch in view run again at full rate
//! (`jobs::window_of`), against the whole run the plots were made from (`jobs::simulation`), and the
//! browser's Monte Carlo step (one run, `jobs::monte_carlo_steps`), which holds one frame of the page.
//!
//! `cargo bench -p sinsim-gui --bench zoom`. For the built-in examples `paper` (780 s at 100 Hz) and
//! `car-gnss` (547 s at 200 Hz with the filter and smoother): the whole run, a 10 s stretch at the
//! start, the middle and the end (the run streams from t = 0 and stops after the stretch), and one
//! Monte Carlo run. The median of 5 repetitions of each.

use sinsim_gui::jobs::{monte_carlo_steps, simulation, window_of, Stepper};
use std::sync::atomic::{AtomicBool, AtomicU64};
use std::time::Instant;

fn run<T>(mut step: Stepper<T>) {
    let (cancel, done) = (AtomicBool::new(false), AtomicU64::new(0));
    loop {
        if let Some(r) = step(&cancel, &done) {
            assert!(r.is_ok());
            return;
        }
    }
}

fn median_ms(mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..5)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[2]
}

fn main() {
    println!("| scenario | work | median |");
    println!("| --- | --- | --- |");
    for name in ["paper", "car-gnss"] {
        let text = sinsim_gui::examples::example(name).expect("built in");
        let s = sinsim::scenario::Scenario::from_toml_str(text, name).expect("valid");
        let d = s.plan().expect("plans").duration();
        let row = |what: &str, ms: f64| println!("| {name} | {what} | {ms:.0} ms |");
        row(
            &format!("whole run, {d:.0} s"),
            median_ms(|| run(simulation(s.clone()))),
        );
        for (where_, a) in [("start", 0.0), ("middle", d / 2.0 - 5.0), ("end", d - 10.0)] {
            row(
                &format!("10 s stretch at the {where_}"),
                median_ms(|| run(window_of(s.clone(), (a, a + 10.0)))),
            );
        }
        row(
            "one Monte Carlo run (a browser step)",
            median_ms(|| {
                // The first step sets up and runs run 0; the second runs run 1 and finishes.
                let mut step = monte_carlo_steps(s.clone(), 2);
                let (c, n) = (AtomicBool::new(false), AtomicU64::new(0));
                assert!(step(&c, &n).is_none());
            }),
        );
    }
}
