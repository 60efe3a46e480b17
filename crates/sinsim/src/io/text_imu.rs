//! Plain-text increment files of other tools:
//!
//! - PSINS `[wm, vm, t]`: one row per sample, Δθ x y z [rad], Δv x y z [m/s], t [s]; body right-forward-up
//!   (PSINS's own convention, the same as sinsim's).
//! - KF-GINS: one row per sample, t [s of GPS week], Δθ x y z [rad], Δv x y z [m/s]; body
//!   forward-right-down (converted here: x_rfu = y_frd, y_rfu = x_frd, z_rfu = −z_frd).
//!
//! Fields may be separated by spaces, tabs or commas; `%` and `#` start comment lines; a first line that
//! is not numeric is taken as a header and skipped.

use super::ReadError;
use crate::frames::BodyVec;
use crate::records::ImuIncrement;

/// The column layout of a text increment file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// PSINS `[wm, vm, t]`, right-forward-up.
    PsinsWmVm,
    /// KF-GINS `[t, Δθ, Δv]`, forward-right-down.
    KfGins,
}

/// Parses a text increment file in `layout`. Intervals are the differences of successive times; the
/// first interval equals the second.
pub fn parse(text: &str, origin: &str, layout: Layout) -> Result<Vec<ImuIncrement>, ReadError> {
    let err = |line: Option<usize>, message: String| ReadError {
        origin: origin.to_string(),
        line,
        message,
    };
    if super::cr_only(text.split('\n').next().unwrap_or("")) {
        return Err(ReadError {
            origin: origin.to_string(),
            line: None,
            message: super::CR_ONLY.into(),
        });
    }
    let mut rows: Vec<(usize, [f64; 7])> = Vec::new();
    for (n, line) in super::strip_bom(text).lines().enumerate() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('%') || t.starts_with('#') {
            continue;
        }
        let v = match super::finite_numbers(t) {
            Ok(v) => v,
            Err(_) if rows.is_empty() && n == 0 && super::is_header(t) => continue, // a header
            Err(m) => return Err(err(Some(n + 1), format!("{m}: `{t}`"))),
        };
        if v.len() < 7 {
            return Err(err(
                Some(n + 1),
                format!(
                    "{} fields; a row has 7 ({})",
                    v.len(),
                    match layout {
                        Layout::PsinsWmVm => "Δθ x y z, Δv x y z, t",
                        Layout::KfGins => "t, Δθ x y z, Δv x y z",
                    }
                ),
            ));
        }
        let r = match layout {
            Layout::PsinsWmVm => [v[6], v[0], v[1], v[2], v[3], v[4], v[5]],
            Layout::KfGins => [v[0], v[2], v[1], -v[3], v[5], v[4], -v[6]],
        };
        if let Some((_, p)) = rows.last() {
            if rows.len() >= 2 {
                let first = rows[1].1[0] - rows[0].1[0];
                if let Some(m) = super::gap(r[0], r[0] - p[0], first) {
                    return Err(err(Some(n + 1), m));
                }
            }
            if r[0] <= p[0] {
                return Err(err(
                    Some(n + 1),
                    format!(
                        "time {} s does not increase (previous row {} s)",
                        r[0], p[0]
                    ),
                ));
            }
        }
        rows.push((n + 1, r));
    }
    if rows.len() < 2 {
        return Err(err(
            None,
            format!("{} data rows; at least 2 are needed", rows.len()),
        ));
    }
    let first_dt = rows[1].1[0] - rows[0].1[0];
    Ok(rows
        .iter()
        .enumerate()
        .map(|(k, (_, r))| ImuIncrement {
            t: r[0],
            dt: if k == 0 {
                first_dt
            } else {
                r[0] - rows[k - 1].1[0]
            },
            dtheta: BodyVec::new(r[1], r[2], r[3]),
            dvel: BodyVec::new(r[4], r[5], r[6]),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layouts_and_frames() {
        let psins =
            "% wm vm t\n1e-4 2e-4 3e-4 0.01 0.02 0.098 0.01\n1e-4 2e-4 3e-4 0.01 0.02 0.098 0.02\n";
        let v = parse(psins, "p.txt", Layout::PsinsWmVm).unwrap();
        assert_eq!(v[1].dtheta.to_array(), [1e-4, 2e-4, 3e-4]);
        assert!((v[1].dt - 0.01).abs() < 1e-15);
        // KF-GINS forward-right-down: forward 2e-4, right 1e-4, down -3e-4 → RFU [1e-4, 2e-4, 3e-4].
        let kf =
            "100.00 2e-4 1e-4 -3e-4 0.02 0.01 -0.098\n100.01 2e-4 1e-4 -3e-4 0.02 0.01 -0.098\n";
        let k = parse(kf, "k.txt", Layout::KfGins).unwrap();
        assert_eq!(k[0].dtheta.to_array(), [1e-4, 2e-4, 3e-4]);
        assert_eq!(k[0].dvel.to_array(), [0.01, 0.02, 0.098]);
        let e = parse("1 2 3 4 5 6 7\n1 2 x 4 5 6 8\n", "b.txt", Layout::PsinsWmVm).unwrap_err();
        assert_eq!(e.line, Some(2));
        let e = parse("1 2 3\n", "c.txt", Layout::KfGins).unwrap_err();
        assert!(e.message.contains("3 fields; a row has 7"), "{e}");
    }
}
