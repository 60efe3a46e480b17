//! GNSS fix files: sinsim's `gnss.csv` (σ in the file), NaveGo's `gnss.csv` (`t_s, lat_rad, lon_rad, h_m,
//! vN_mps, vE_mps, vD_mps`; no σ, so it must be given) and KF-GINS's positions (`t lat lon h σN σE σU`,
//! space- or comma-separated, no header). Read whole: a day of fixes at 10 Hz is a few MB.

use super::ReadError;
use crate::frames::NavVec;
use crate::records::{Geodetic, GnssFix};
use std::path::Path;

/// σ the file lacks or that should replace its own: position [E, N, U] [m] and velocity [m/s].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SigmaOverride {
    /// Position σ [E, N, U] [m].
    pub position: Option<[f64; 3]>,
    /// Velocity σ [E, N, U] [m/s]; without it a file's velocities are not used.
    pub velocity: Option<[f64; 3]>,
}

/// Reads every fix of `path`.
pub fn read(path: &Path, sigma: SigmaOverride) -> Result<Vec<GnssFix>, ReadError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ReadError {
        origin: origin.clone(),
        line: None,
        message: format!("cannot read: {e}"),
    })?;
    parse(&text, &origin, sigma)
}

/// Parses a fix file's text.
pub fn parse(text: &str, origin: &str, sigma: SigmaOverride) -> Result<Vec<GnssFix>, ReadError> {
    let err = |line: Option<usize>, message: String| ReadError {
        origin: origin.to_string(),
        line,
        message,
    };
    let text = super::strip_bom(text);
    let first = text.lines().next().unwrap_or("");
    let names: Vec<&str> = first.split(',').map(str::trim).collect();
    let col = |n: &str| names.iter().position(|x| *x == n);
    enum Layout {
        Sinsim { vel: bool },
        Navego,
        Kfgins,
    }
    let layout = if col("lat_deg").is_some() && col("sigma_E_m").is_some() {
        Layout::Sinsim {
            vel: col("vE_mps").is_some(),
        }
    } else if col("lat_rad").is_some() && col("vD_mps").is_some() {
        Layout::Navego
    } else if super::finite_numbers(first.trim()).is_ok_and(|v| v.len() >= 7) {
        Layout::Kfgins
    } else {
        return Err(err(
            Some(1),
            "unknown GNSS file layout: expected sinsim's gnss.csv header, NaveGo's (t_s, lat_rad, lon_rad, \
             h_m, vN_mps, vE_mps, vD_mps) or KF-GINS positions (t lat lon h σN σE σU)"
                .into(),
        ));
    };
    let skip = usize::from(!matches!(layout, Layout::Kfgins));
    let mut out: Vec<GnssFix> = Vec::new();
    for (n, line) in text.lines().enumerate().skip(skip) {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') || t.starts_with('%') {
            continue;
        }
        let v = super::finite_numbers(t).map_err(|m| err(Some(n + 1), m))?;
        let need = match layout {
            Layout::Sinsim { vel: true } => 10,
            _ => 7,
        };
        if v.len() < need {
            return Err(err(
                Some(n + 1),
                format!("{} fields; a row has {need}", v.len()),
            ));
        }
        let (pos, vel, sig) = match layout {
            Layout::Sinsim { vel } => {
                let p = Geodetic::new(v[1].to_radians(), v[2].to_radians(), v[3]);
                let (ve, s0) = if vel {
                    (Some(NavVec::new(v[4], v[5], v[6])), 7)
                } else {
                    (None, 4)
                };
                (p, ve, Some([v[s0], v[s0 + 1], v[s0 + 2]]))
            }
            Layout::Navego => (
                Geodetic::new(v[1], v[2], v[3]),
                Some(NavVec::new(v[5], v[4], -v[6])),
                None,
            ),
            Layout::Kfgins => (
                Geodetic::new(v[1].to_radians(), v[2].to_radians(), v[3]),
                None,
                Some([v[5], v[4], v[6]]),
            ),
        };
        if pos.lat.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(err(
                Some(n + 1),
                format!("latitude {}° out of range", pos.lat.to_degrees()),
            ));
        }
        let sigma_position = sigma.position.or(sig).ok_or_else(|| {
            err(
                None,
                "the file gives no σ of its fixes; give --gnss-sigma E,N,U (metres)".into(),
            )
        })?;
        if let Some(s) = sigma_position.iter().find(|s| s.is_nan() || **s <= 0.0) {
            return Err(err(Some(n + 1), format!("position σ {s} m; allowed: > 0")));
        }
        let velocity = vel.filter(|_| sigma.velocity.is_some());
        if let Some(p) = out.last() {
            if v[0] <= p.t {
                return Err(err(
                    Some(n + 1),
                    format!("time {} s does not increase (previous fix {} s)", v[0], p.t),
                ));
            }
        }
        out.push(GnssFix {
            t: v[0],
            position: pos,
            velocity,
            sigma_position,
            sigma_velocity: velocity.and(sigma.velocity),
        });
    }
    if out.is_empty() {
        return Err(err(None, "no fixes".into()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_layouts() {
        let s = "t_s,lat_deg,lon_deg,h_m,sigma_E_m,sigma_N_m,sigma_U_m\n1,30,114,20,0.1,0.2,0.3\n";
        let f = parse(s, "a", SigmaOverride::default()).unwrap();
        assert_eq!(f[0].sigma_position, [0.1, 0.2, 0.3]);
        assert!((f[0].position.lat - 30f64.to_radians()).abs() < 1e-15);
        let k = "1 30 114 20 0.2 0.1 0.3\n2 30 114 20 0.2 0.1 0.3\n";
        let f = parse(k, "b", SigmaOverride::default()).unwrap();
        assert_eq!(f.len(), 2);
        assert_eq!(
            f[0].sigma_position,
            [0.1, 0.2, 0.3],
            "σN σE σU reordered to E N U"
        );
        let n = "t_s,lat_rad,lon_rad,h_m,vN_mps,vE_mps,vD_mps\n0,-0.5,-1.2,700,1,2,0.5\n";
        assert!(parse(n, "c", SigmaOverride::default())
            .unwrap_err()
            .message
            .contains("--gnss-sigma"));
        let f = parse(
            n,
            "c",
            SigmaOverride {
                position: Some([5.0, 5.0, 10.0]),
                velocity: Some([0.05; 3]),
            },
        )
        .unwrap();
        assert_eq!(f[0].velocity.unwrap().to_array(), [2.0, 1.0, -0.5]);
    }
}
