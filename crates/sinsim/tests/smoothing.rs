//! Smooth motion transitions (`[motion] smoothing_s`): the segments keep their results exactly, the
//! truth stays exact, and the navigator closes on ideal data at any rate.

use sinsim::nav::{NavConfig, VelocityRotation};
use sinsim::scenario::Scenario;
use sinsim::validation::closure::closure;

const PAPER: &str = include_str!("../../../examples/paper.toml");

fn paper(smoothing_s: f64) -> Scenario {
    let mut s = Scenario::from_toml_str(PAPER, "paper.toml").unwrap();
    s.motion.smoothing_s = smoothing_s;
    s
}

#[test]
fn grid_probe() {
    for w in [0.5] {
        for rate in [100.0, 200.0] {
            let mut line = format!("w {w} rate {rate}:");
            for n in 1..=6 {
                let mut s = paper(w);
                s.nav.config = NavConfig { subsamples: n, one_plus_previous: false, velocity_rotation: VelocityRotation::Exact };
                let c = closure(&s, rate, true).unwrap();
                line += &format!(" [{:.1e} m {:.1e} m/s {:.1e}\"]", c.horizontal, c.velocity, c.attitude_arcsec);
                s.nav.config.velocity_rotation = VelocityRotation::SecondOrder;
                let c = closure(&s, rate, true).unwrap();
                line += &format!(" so {:.1e}", c.horizontal);
                if n == 1 {
                    s.nav.config.one_plus_previous = true;
                    s.nav.config.velocity_rotation = VelocityRotation::Exact;
                    let c = closure(&s, rate, true).unwrap();
                    line += &format!(" opp {:.1e}", c.horizontal);
                }
            }
            println!("{line}");
        }
    }
}
