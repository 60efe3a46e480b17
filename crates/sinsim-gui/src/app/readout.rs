//! The hover readout of the plots over time: at the pointer's time, the value of the nearest point
//! of each series with its unit, and the segment being flown then.

use crate::jobs::{Series, SimResult};
use egui_plot::PlotUi;
use sinsim::Named;

/// The point of `s` (sorted by time) nearest in time to `t`.
pub fn nearest(s: &Series, t: f64) -> Option<[f64; 2]> {
    let i = s.partition_point(|p| p[0] < t);
    let after = s.get(i);
    let before = i.checked_sub(1).and_then(|j| s.get(j));
    match (before, after) {
        (Some(b), Some(a)) => Some(if t - b[0] <= a[0] - t { *b } else { *a }),
        (Some(p), None) | (None, Some(p)) => Some(*p),
        (None, None) => None,
    }
}

/// The segment (1-based number and kind) flown at time `t` of `r`.
pub fn segment_at(r: &SimResult, t: f64) -> Option<(usize, &'static str)> {
    let k = r
        .boundary_times
        .partition_point(|s| *s <= t)
        .checked_sub(1)?;
    r.track.get(k).map(|(kind, _)| (k + 1, kind.name()))
}

/// A value in four significant digits, in exponent form when tiny or huge.
fn value_text(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else {
        let decimals = if a == 0.0 {
            0
        } else {
            (3 - a.log10().floor() as i32).max(0) as usize
        };
        format!("{v:.decimals$}")
    }
}

/// The readout's text at time `t`: the time, the segment, and each series' nearest value in `unit`.
pub fn readout_text(r: &SimResult, t: f64, series: &[(&str, &Series)], unit: &str) -> String {
    let mut text = format!("t = {t:.2} s");
    if let Some((n, kind)) = segment_at(r, t) {
        text.push_str(&format!(" · segment {n} ({kind})"));
    }
    for (name, s) in series {
        if let Some(p) = nearest(s, t) {
            text.push_str(&format!("\n{name}: {} {unit}", value_text(p[1])));
        }
    }
    text
}

/// Shows the readout beside the pointer while it is over the plot `p`.
pub fn readout(p: &PlotUi, r: &SimResult, series: &[(&str, &Series)], unit: &str) {
    if !p.response().hovered() {
        return;
    }
    let Some(c) = p.pointer_coordinate() else {
        return;
    };
    let text = readout_text(r, c.x, series, unit);
    p.response().clone().on_hover_text_at_pointer(text);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_point_and_the_value_text() {
        let s: Series = vec![[0.0, 1.0], [1.0, 2.0], [2.0, 3.0]];
        assert_eq!(nearest(&s, -5.0), Some([0.0, 1.0]));
        assert_eq!(nearest(&s, 1.4), Some([1.0, 2.0]));
        assert_eq!(nearest(&s, 1.6), Some([2.0, 3.0]));
        assert_eq!(nearest(&s, 9.0), Some([2.0, 3.0]));
        assert_eq!(nearest(&Vec::new(), 1.0), None);
        assert_eq!(value_text(0.0), "0");
        assert_eq!(value_text(12.3456), "12.35");
        assert_eq!(value_text(0.0123456), "0.01235");
        assert_eq!(value_text(2091.7488), "2092");
        assert_eq!(value_text(1.5e-6), "1.500e-6");
    }
}
