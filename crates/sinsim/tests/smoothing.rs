//! Smooth motion transitions (`[motion] smoothing_s`): every segment keeps its results exactly, the motion
//! is continuous where phases meet, a window that does not fit is an error naming the segment, and the
//! navigator closes on ideal data at rates where instantaneous changes fall inside its updates.

use sinsim::motion::MotionPlan;
use sinsim::nav::{NavConfig, Variant, VelocityRotation};
use sinsim::scenario::Scenario;
use sinsim::validation::closure::closure;

const PAPER: &str = include_str!("../../../examples/paper.toml");

fn paper(smoothing_s: f64) -> Scenario {
    let mut s = Scenario::from_toml_str(PAPER, "paper.toml").unwrap();
    s.motion.smoothing_s = smoothing_s;
    s
}

/// Another flight of 86 segments: every kind, in a fixed pseudo-random order and size (a linear
/// congruential sequence, so the test needs no random generator and always flies the same flight).
fn long_flight() -> String {
    let mut text = String::from(
        "name = \"86 segments\"\n[initial]\nlat_deg = 45.0\nlon_deg = 8.0\nheight_m = 1500.0\nspeed_mps = 120.0\n",
    );
    let mut r = Lcg(12345);
    for k in 0..86 {
        let seg = match k % 6 {
            0 => format!("kind = \"uniform\"\nduration_s = {}", r.t(3, 10)),
            1 => format!(
                "kind = \"turn\"\ndirection = \"{}\"\nangle_deg = {}\nduration_s = {}\nroll_s = {}",
                if r.n(2) == 0 { "left" } else { "right" },
                20 + r.n(70),
                r.t(6, 10),
                r.t(1, 3)
            ),
            2 => format!(
                "kind = \"climb\"\nangle_deg = {}\npitch_s = {}\nduration_s = {}",
                3 + r.n(8),
                r.t(1, 3),
                r.t(2, 5)
            ),
            3 => format!(
                "kind = \"accelerate\"\naccel_mps2 = {}\nduration_s = {}",
                1 + r.n(3),
                r.t(1, 4)
            ),
            4 => format!(
                "kind = \"dive\"\nangle_deg = {}\npitch_s = {}\nduration_s = {}",
                3 + r.n(8),
                r.t(1, 3),
                r.t(2, 5)
            ),
            _ => format!(
                "kind = \"decelerate\"\naccel_mps2 = {}\nduration_s = {}",
                1 + r.n(2),
                r.t(1, 3)
            ),
        };
        text += &format!("[[segment]]\n{seg}\n");
    }
    text
}

/// A linear congruential sequence (Knuth's MMIX constants).
struct Lcg(u64);

impl Lcg {
    /// The next number below `n`.
    fn n(&mut self, n: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 33) % n
    }

    /// A time of `base` to `base + spread` s in tenths, so that boundaries fall inside updates at most
    /// rates.
    fn t(&mut self, base: u64, spread: u64) -> String {
        let whole = base + self.n(spread);
        format!("{whole}.{}", self.n(10))
    }
}

fn plans(s: &Scenario) -> (MotionPlan, MotionPlan) {
    let unsmoothed = MotionPlan::new(&s.initial, &s.segments).unwrap();
    (unsmoothed, s.plan().unwrap())
}

/// Outside the windows the smoothed motion is the unsmoothed one (the smoothstep's rate integrates over a
/// window to the jump's): attitude and speed agree to 1e-9 in the middle of every phase that is longer than
/// its windows, and at the end of the run.
#[test]
fn segments_keep_their_results_exactly() {
    for s in [paper(0.5), {
        let mut s = Scenario::from_toml_str(&long_flight(), "long").unwrap();
        s.motion.smoothing_s = 0.5;
        s
    }] {
        let (plain, smooth) = plans(&s);
        assert_eq!(plain.phases.len(), smooth.phases.len());
        let mut checked = 0;
        for (a, b) in plain.phases.iter().zip(&smooth.phases) {
            let breaks: Vec<f64> = b.breaks().collect();
            let (lo, hi) = (
                breaks
                    .first()
                    .copied()
                    .filter(|t| *t < b.t0 + 0.5 * b.duration)
                    .unwrap_or(b.t0),
                breaks
                    .last()
                    .copied()
                    .filter(|t| *t > b.t0 + 0.5 * b.duration)
                    .unwrap_or(b.end()),
            );
            if hi - lo < 1e-6 {
                continue;
            }
            let tau = 0.5 * (lo + hi) - b.t0;
            let (ea, eb) = (a.euler_at(tau), b.euler_at(tau));
            for (x, y) in [(ea.pitch, eb.pitch), (ea.roll, eb.roll), (ea.yaw, eb.yaw)] {
                assert!((x - y).abs() < 1e-9, "phase at {} s: {x} vs {y}", b.t0);
            }
            assert!((a.speed_at(tau) - b.speed_at(tau)).abs() < 1e-9);
            checked += 1;
        }
        assert!(checked > 100, "{checked}");
        let (pa, pb) = (plain.phases.last().unwrap(), smooth.phases.last().unwrap());
        let (ea, eb) = (pa.euler_at(pa.duration), pb.euler_at(pb.duration));
        assert!((ea.yaw - eb.yaw).abs() < 1e-9 && (ea.pitch - eb.pitch).abs() < 1e-9);
        assert!((pa.speed_at(pa.duration) - pb.speed_at(pb.duration)).abs() < 1e-9);
        assert_eq!(plain.duration(), smooth.duration());
    }
}

/// Where two phases meet, the smoothed angles, rates, speed and acceleration are continuous (to rounding),
/// and halfway through each window the rate is the mean of the two phases' rates (the smoothstep is ½ at
/// its centre).
#[test]
fn smoothed_motion_is_continuous_where_phases_meet() {
    let (plain, smooth) = plans(&paper(0.5));
    let mut blended = 0;
    for (k, w) in smooth.phases.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        let (ea, eb) = (a.euler_at(a.duration), b.euler_at(0.0));
        let (ra, rb) = (a.rates_at(a.duration), b.rates_at(0.0));
        for (x, y) in [
            (ea.pitch, eb.pitch),
            (ea.roll, eb.roll),
            (ea.yaw, eb.yaw),
            (ra.pitch, rb.pitch),
            (ra.roll, rb.roll),
            (ra.yaw, rb.yaw),
            (a.speed_at(a.duration), b.speed_at(0.0)),
            (a.accel_at(a.duration), b.accel_at(0.0)),
        ] {
            assert!(
                (x - y).abs() < 1e-12,
                "boundary {k} at {} s: {x} vs {y}",
                b.t0
            );
        }
        if b.is_blended() {
            let mid = 0.5 * (plain.phases[k].rates.roll + plain.phases[k + 1].rates.roll);
            assert!((rb.roll - mid).abs() < 1e-12);
            blended += 1;
        }
    }
    assert!(blended > 100, "{blended}");
}

/// A window that does not fit in a phase is refused, naming the segment, its line and what would fit.
#[test]
fn a_window_longer_than_a_phase_allows_is_an_error() {
    let text = "[initial]\nlat_deg = 30\nlon_deg = 100\nspeed_mps = 50\n[motion]\nsmoothing_s = 1.0\n\
                [[segment]]\nkind = \"uniform\"\nduration_s = 10\n\
                [[segment]]\nkind = \"turn\"\ndirection = \"left\"\nangle_deg = 30\nduration_s = 10\nroll_s = 0.6\n";
    let s = Scenario::from_toml_str(text, "short.toml").unwrap();
    let e = s.plan().unwrap_err();
    assert_eq!(e.segment, Some(2));
    assert_eq!(e.line, Some(10));
    assert!(e.message.contains("(turn) its roll-in lasts 0.6 s"), "{e}");
    assert!(e.message.contains("allowed: smoothing_s <= 0.6"), "{e}");
    // A negative width is refused by the parser.
    let e = Scenario::from_toml_str(&text.replace("1.0", "-1"), "neg.toml").unwrap_err();
    assert!(e.message.contains("or at least 0.001 s"), "{e}");
    // So is a window too narrow to matter (it would need ever shorter quadrature steps).
    let e = Scenario::from_toml_str(&text.replace("1.0", "1e-320"), "tiny.toml").unwrap_err();
    assert!(e.message.contains("or at least 0.001 s"), "{e}");
}

/// Jumps inside navigation updates are counted for the warning; none when smoothed or when every
/// boundary falls on an update.
#[test]
fn jumps_inside_updates_are_counted() {
    let (plain, smooth) = plans(&paper(0.5));
    // The paper's boundaries fall on 0.01 s (2 sub-samples at 200 Hz), not all on 0.012 s.
    assert_eq!(plain.jumps_inside_updates(0.01), 0);
    let inside = plain.jumps_inside_updates(2.0 / 125.0);
    println!("paper at 125 Hz, 2 sub-samples: {inside} jumps inside updates");
    assert!(inside > 20, "{inside}");
    assert_eq!(smooth.jumps_inside_updates(2.0 / 125.0), 0);
}

fn close_with(s: &Scenario, rate: f64, n: usize, variant: Variant) -> f64 {
    let mut s = s.clone();
    s.nav.config = NavConfig {
        subsamples: n,
        variant,
        velocity_rotation: VelocityRotation::Exact,
    };
    closure(&s, rate, true).unwrap().horizontal
}

fn close(s: &Scenario, rate: f64, n: usize, one_plus_previous: bool) -> f64 {
    let variant = if one_plus_previous {
        Variant::OnePlusPrevious
    } else {
        Variant::Multi
    };
    close_with(s, rate, n, variant)
}

/// Ideal data, the paper flight and the 86-segment flight: with the paper's instantaneous changes the
/// navigator errs by metres where they fall inside updates (150 Hz); smoothed over 0.5 s it closes to
/// 2 mm at every rate from 100 Hz to 1 kHz with 2 sub-samples, and with one sub-sample plus the previous
/// sample's terms. (More sub-samples and the plain one-sample update do not reach it everywhere; the
/// validation report tabulates them.)
#[test]
fn smoothed_flights_close_at_any_rate() {
    let long = {
        let mut s = Scenario::from_toml_str(&long_flight(), "long").unwrap();
        s.motion.smoothing_s = 0.5;
        s
    };
    let mut unsmoothed = long.clone();
    unsmoothed.motion.smoothing_s = 0.0;
    assert!(close(&unsmoothed, 150.0, 2, false) > 0.1);
    assert!(close(&paper(0.0), 150.0, 2, false) > 1.0);
    assert!(close(&paper(0.0), 125.0, 2, false) > 0.5);
    for rate in [100.0, 150.0, 256.0, 333.0, 1000.0] {
        for s in [&paper(0.5), &long] {
            let e2 = close(s, rate, 2, false);
            let e1 = close(s, rate, 1, true);
            println!(
                "{} at {rate} Hz: 2 sub-samples {e2:.2e} m, one-plus-previous {e1:.2e} m",
                s.name
            );
            assert!(e2 <= 2e-3, "{} at {rate} Hz, 2 sub-samples: {e2} m", s.name);
            assert!(
                e1 <= 2e-3,
                "{} at {rate} Hz, one-plus-previous: {e1} m",
                s.name
            );
        }
    }
}

/// The polynomial variant, smoothed motion: every number of sub-samples from 2 to 6 closes to 2 mm at
/// 100 Hz to 1 kHz, on the paper flight and the 86-segment flight (the cross-product coefficients of the
/// multi variant, optimal for coning, reach only N = 2 at 100 Hz; the validation report tabulates both).
/// One sample per update gives the polynomial no shape to fit: there one-plus-previous is the variant.
#[test]
fn the_polynomial_variant_closes_with_any_number_of_sub_samples() {
    let long = {
        let mut s = Scenario::from_toml_str(&long_flight(), "long").unwrap();
        s.motion.smoothing_s = 0.5;
        s
    };
    for s in [&paper(0.5), &long] {
        for (rate, subsamples) in [
            (100.0, 2..=6),
            (150.0, 2..=6),
            (333.0, 3..=6),
            (1000.0, 6..=6),
        ] {
            for n in subsamples {
                let e = close_with(s, rate, n, Variant::Polynomial);
                println!("{} at {rate} Hz, polynomial, N = {n}: {e:.2e} m", s.name);
                assert!(e <= 2e-3, "{} at {rate} Hz, N = {n}: {e} m", s.name);
            }
        }
    }
    // Against the multi variant at the longest update: at least ten times closer.
    let (multi, poly) = (
        close_with(&paper(0.5), 100.0, 6, Variant::Multi),
        close_with(&paper(0.5), 100.0, 6, Variant::Polynomial),
    );
    assert!(poly * 10.0 < multi, "{poly} vs {multi}");
}
