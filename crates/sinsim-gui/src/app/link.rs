//! A link into the window: the page address's query (`?example=car-gnss&tab=gnss&montecarlo=20`)
//! opens an example, shows a tab, starts a Monte Carlo or live mode, so that a colleague can be sent
//! the view meant, and a test can drive the page in a browser without clicks.

use super::{SinsimApp, Tab};

/// The keys a link may have, with what each takes.
pub const LINK_KEYS: &str = "example=NAME, tab=trajectory|motion|imu|errors|gnss|alignment|table, \
                             montecarlo=RUNS, live=SPEEDUP";

/// The tab a link names.
fn tab_named(name: &str) -> Option<Tab> {
    Some(match name {
        "trajectory" => Tab::Trajectory,
        "motion" => Tab::Motion,
        "imu" => Tab::Imu,
        "errors" => Tab::Errors,
        "gnss" => Tab::Fusion,
        "alignment" => Tab::Align,
        "table" => Tab::Table,
        _ => return None,
    })
}

impl SinsimApp {
    /// Follows the link `query` (with or without its leading `?`): the example first, then the tab,
    /// the Monte Carlo and live mode. A key or value it does not know stops it there, with the status
    /// line naming the key and what is allowed; what came before stays done.
    pub fn follow_link(&mut self, query: &str) {
        let query = query.strip_prefix('?').unwrap_or(query);
        let mut pairs = Vec::new();
        for part in query.split('&').filter(|p| !p.is_empty()) {
            let (k, v) = part.split_once('=').unwrap_or((part, ""));
            pairs.push((k, v));
        }
        let order = ["example", "tab", "montecarlo", "live"];
        if let Some((k, _)) = pairs.iter().find(|(k, _)| !order.contains(k)) {
            self.status = format!("link: no key `{k}`; allowed: {LINK_KEYS}");
            return;
        }
        for key in order {
            let Some(&(_, v)) = pairs.iter().find(|(k, _)| *k == key) else {
                continue;
            };
            let ok = match key {
                "example" => {
                    let known = crate::examples::example(v).is_some();
                    if known {
                        self.open_example(v);
                    } else {
                        let names: Vec<&str> =
                            crate::examples::EXAMPLES.iter().map(|(n, _)| *n).collect();
                        self.status = format!(
                            "link: example `{v}` is not one; allowed: {}",
                            names.join(", ")
                        );
                    }
                    known
                }
                "tab" => match tab_named(v) {
                    Some(t) => {
                        self.tab = t;
                        true
                    }
                    None => {
                        self.status = format!(
                            "link: tab `{v}` is not one; allowed: trajectory, motion, imu, errors, \
                             gnss, alignment, table"
                        );
                        false
                    }
                },
                "montecarlo" => {
                    self.mc_runs = v.to_string();
                    self.start_monte_carlo();
                    self.mc_job.is_some()
                }
                _ => match v.parse::<f64>() {
                    Ok(x) if (0.25..=20.0).contains(&x) => {
                        self.start_live();
                        if let Some(l) = self.live.as_mut() {
                            l.speedup = x;
                        }
                        self.live.is_some()
                    }
                    _ => {
                        self.status = format!(
                            "link: live `{v}` is not a speed-up; allowed: a number from 0.25 to 20"
                        );
                        false
                    }
                },
            };
            if !ok {
                return;
            }
        }
    }
}
