//! GNSS fix files: CSVs read by their header's column names — `t_s`, `lat_deg` or `lat_rad`, `lon_deg` or
//! `lon_rad`, `h_m`, optionally a velocity (`vE_mps, vN_mps, vU_mps` or `vN_mps, vE_mps, vD_mps`) and the
//! position σ (`sigma_E_m, sigma_N_m, sigma_U_m`) — which covers sinsim's `gnss.csv`, NaveGo's `gnss.csv`
//! (radians, NED velocity) and a raw position log (`navego-rover/gps.csv`); and KF-GINS's positions
//! (`t lat lon h σN σE σU`, space- or comma-separated, no header). A file without σ needs them given.
//! Read whole: a day of fixes at 10 Hz is a few MB.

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
    let (mut r, origin) = super::open_buffered(path)?;
    // Line by line, each capped: a file without line ends is refused at once, not read whole.
    let mut text = String::new();
    loop {
        let n = super::read_line_capped(&mut r, &mut text).map_err(|e| ReadError {
            origin: origin.clone(),
            line: Some(text.lines().count() + 1),
            message: super::read_failure(&e),
        })?;
        if n == 0 {
            break;
        }
    }
    parse(&text, &origin, sigma)
}

/// Where a fix's values are.
struct Layout {
    time: usize,
    position: [usize; 3],
    degrees: bool,
    /// Velocity columns in the file's order, and whether NED.
    velocity: Option<([usize; 3], bool)>,
    sigma: Option<[usize; 3]>,
    /// KF-GINS positions: t lat lon h σN σE σU, no header.
    kfgins: bool,
}

/// What the header must name, for messages.
const EXPECTED: &str =
    "a header naming t_s, lat_deg or lat_rad, lon_deg or lon_rad, h_m and optionally vE_mps, \
vN_mps, vU_mps (or vN_mps, vE_mps, vD_mps) and sigma_E_m, sigma_N_m, sigma_U_m (sinsim's gnss.csv, \
NaveGo's gnss.csv, a position log), or KF-GINS positions without a header (t lat lon h σN σE σU)";

impl Layout {
    fn from_header(names: &[&str]) -> Result<Self, String> {
        let col = |n: &str| names.iter().position(|x| *x == n);
        let time = col("t_s").ok_or("no `t_s` column")?;
        let (lat, deg) = col("lat_deg")
            .map(|i| (i, true))
            .or_else(|| col("lat_rad").map(|i| (i, false)))
            .ok_or("no `lat_deg` or `lat_rad` column")?;
        let lon = col(if deg { "lon_deg" } else { "lon_rad" }).ok_or(if deg {
            "no `lon_deg` column beside `lat_deg`"
        } else {
            "no `lon_rad` column beside `lat_rad`"
        })?;
        let h = col("h_m").ok_or("no `h_m` column")?;
        let enu = [col("vE_mps"), col("vN_mps"), col("vU_mps")];
        let ned = [col("vN_mps"), col("vE_mps"), col("vD_mps")];
        let velocity = if let [Some(a), Some(b), Some(c)] = enu {
            Some(([a, b, c], false))
        } else if let [Some(a), Some(b), Some(c)] = ned {
            Some(([a, b, c], true))
        } else if enu.iter().chain(&ned).any(Option::is_some) {
            return Err("an incomplete velocity: vE_mps, vN_mps with vU_mps or vD_mps".into());
        } else {
            None
        };
        let sig = [col("sigma_E_m"), col("sigma_N_m"), col("sigma_U_m")];
        let sigma = match sig {
            [Some(a), Some(b), Some(c)] => Some([a, b, c]),
            [None, None, None] => None,
            _ => return Err("an incomplete σ: sigma_E_m, sigma_N_m and sigma_U_m".into()),
        };
        Ok(Layout {
            time,
            position: [lat, lon, h],
            degrees: deg,
            velocity,
            sigma,
            kfgins: false,
        })
    }
}

/// Parses a fix file's text.
pub fn parse(text: &str, origin: &str, sigma: SigmaOverride) -> Result<Vec<GnssFix>, ReadError> {
    let err = |line: Option<usize>, message: String| ReadError {
        origin: origin.to_string(),
        line,
        message,
    };
    if super::cr_only(text.split('\n').next().unwrap_or("")) {
        return Err(err(None, super::CR_ONLY.into()));
    }
    let text = super::strip_bom(text);
    let first = text.lines().next().unwrap_or("");
    let layout = if super::finite_numbers(first.trim()).is_ok_and(|v| v.len() >= 7) {
        Layout {
            time: 0,
            position: [1, 2, 3],
            degrees: true,
            velocity: None,
            sigma: Some([5, 4, 6]),
            kfgins: true,
        }
    } else {
        let names: Vec<&str> = first.split(',').map(super::unquoted).collect();
        Layout::from_header(&names).map_err(|why| {
            err(
                Some(1),
                format!("unknown GNSS file layout ({why}); expected {EXPECTED}"),
            )
        })?
    };
    let skip = usize::from(!layout.kfgins);
    let need = 1 + [
        layout.time,
        layout.position[0],
        layout.position[1],
        layout.position[2],
    ]
    .into_iter()
    .chain(layout.velocity.iter().flat_map(|(v, _)| *v))
    .chain(layout.sigma.iter().flatten().copied())
    .max()
    .unwrap_or(0);
    let mut out: Vec<GnssFix> = Vec::new();
    for (n, line) in text.lines().enumerate().skip(skip) {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') || t.starts_with('%') {
            continue;
        }
        let v = if layout.kfgins {
            super::finite_numbers(t)
        } else {
            // Fields by the header's commas (an empty field is an error, not a shift of the columns).
            t.split(',')
                .map(|w| match w.trim().parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    _ => Err(format!("`{}` is not a finite number", w.trim())),
                })
                .collect()
        }
        .map_err(|m| err(Some(n + 1), m))?;
        if v.len() < need {
            return Err(err(
                Some(n + 1),
                format!("{} fields; a row has {need}", v.len()),
            ));
        }
        let a = |x: f64| if layout.degrees { x.to_radians() } else { x };
        let [lat, lon, h] = layout.position;
        let pos = Geodetic::new(a(v[lat]), a(v[lon]), v[h]);
        let vel = layout.velocity.map(|([x, y, z], ned)| {
            if ned {
                NavVec::new(v[y], v[x], -v[z])
            } else {
                NavVec::new(v[x], v[y], v[z])
            }
        });
        let sig = layout.sigma.map(|[e, nn, u]| [v[e], v[nn], v[u]]);
        let time = v[layout.time];
        if pos.lat.abs() >= std::f64::consts::FRAC_PI_2 {
            return Err(err(
                Some(n + 1),
                format!("latitude {}° out of range", pos.lat.to_degrees()),
            ));
        }
        let sigma_position = sigma.position.or(sig).ok_or_else(|| {
            err(
                None,
                "the file gives no σ of its fixes (no sigma_E_m, sigma_N_m, sigma_U_m columns); give --gnss-sigma \
                 E,N,U (metres, or one number for all)".into(),
            )
        })?;
        if let Some(s) = sigma_position.iter().find(|s| s.is_nan() || **s <= 0.0) {
            return Err(err(Some(n + 1), format!("position σ {s} m; allowed: > 0")));
        }
        let velocity = vel.filter(|_| sigma.velocity.is_some());
        if let Some(p) = out.last() {
            if time <= p.t {
                return Err(err(
                    Some(n + 1),
                    format!(
                        "time {} s does not increase (previous fix {} s)",
                        crate::names::shown_number(time),
                        crate::names::shown_number(p.t)
                    ),
                ));
            }
        }
        out.push(GnssFix {
            t: time,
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
    fn columns_by_name() {
        // A raw position log (as navego-rover/gps.csv): no σ in the file, so it must be given.
        let s = "t_s,lat_deg,lon_deg,h_m\n-5.1,45.5,-73.4,25.6\n-5.0,45.5,-73.4,25.7\n";
        let e = parse(s, "gps.csv", SigmaOverride::default()).unwrap_err();
        assert!(e.message.contains("--gnss-sigma"), "{e}");
        let sig = SigmaOverride {
            position: Some([1.0, 1.0, 2.0]),
            velocity: None,
        };
        let f = parse(s, "gps.csv", sig).unwrap();
        assert_eq!(f.len(), 2);
        assert_eq!(f[0].t, -5.1);
        assert!((f[1].position.height - 25.7).abs() < 1e-12);
        // Other orders and extra columns; NED velocity converted.
        let o = "h_m,sats,lon_deg,t_s,lat_deg,vD_mps,vE_mps,vN_mps\n10,7,114,1,30,0.5,2,1\n";
        let sig = SigmaOverride {
            position: Some([1.0; 3]),
            velocity: Some([0.1; 3]),
        };
        let f = parse(o, "o", sig).unwrap();
        assert_eq!(f[0].velocity.unwrap().to_array(), [2.0, 1.0, -0.5]);
        assert!((f[0].position.lon - 114f64.to_radians()).abs() < 1e-15);
        let e = parse("time,lat,lon\n1,2,3\n", "u", sig).unwrap_err();
        assert!(
            e.message.contains("no `t_s` column") && e.message.contains("expected a header naming"),
            "{e}"
        );
        let e = parse("t_s,lat_deg,lon_deg,h_m\n1,,3,4\n", "u", sig).unwrap_err();
        assert_eq!(e.line, Some(2), "{e}");
    }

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
