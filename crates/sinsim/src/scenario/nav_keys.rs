//! The `[nav]` keys: from the file's values to [`NavSettings`], with messages that name the key.

use super::raw::RawNav;
use crate::names::Named;
use crate::nav::coefficients::MAX_SUBSAMPLES;
use crate::nav::{InitialError, NavSettings, Variant, VelocityRotation, Vertical, VerticalKind};

impl RawNav {
    /// Validates the keys into settings; the error says which key and what is allowed.
    pub fn resolve(&self) -> Result<NavSettings, String> {
        let mut s = NavSettings::default();
        if let Some(n) = self.subsamples {
            if !(1..=MAX_SUBSAMPLES as i64).contains(&n) {
                return Err(format!(
                    "[nav] `subsamples` = {n} is out of range; allowed: 1 to {MAX_SUBSAMPLES}"
                ));
            }
            s.config.subsamples = n as usize;
        }
        /// The value named by `key`, or the message listing the allowed names.
        fn named<T: Named>(key: &str, v: Option<&str>, default: T) -> Result<T, String> {
            match v {
                None => Ok(default),
                Some(v) => T::from_name(v).ok_or_else(|| {
                    format!(
                        "[nav] `{key}` = \"{}\" is not allowed; use {}",
                        super::explain::shown(v),
                        T::choices()
                    )
                }),
            }
        }
        let variant = named("variant", self.variant.as_deref(), Variant::Multi)?;
        if variant == Variant::OnePlusPrevious && s.config.subsamples != 1 {
            return Err(format!(
                "[nav] `variant` = \"one-plus-previous\" needs `subsamples` = 1 (it is {})",
                s.config.subsamples
            ));
        }
        s.config.variant = variant;
        s.config.velocity_rotation = named(
            "velocity_rotation",
            self.velocity_rotation.as_deref(),
            VelocityRotation::Exact,
        )?;
        let tau = self.vertical_time_constant_s.unwrap_or(100.0);
        match named("vertical", self.vertical.as_deref(), VerticalKind::Free)? {
            VerticalKind::Free => {
                if self.vertical_time_constant_s.is_some() {
                    return Err(
                        "[nav] `vertical_time_constant_s` needs `vertical` = \"damped\"".into(),
                    );
                }
            }
            VerticalKind::Damped => {
                if !(tau.is_finite() && (0.1..=1e6).contains(&tau)) {
                    return Err(format!(
                        "[nav] `vertical_time_constant_s` = {} is out of range; allowed: 0.1 to 1e6 seconds",
                        crate::names::shown_number(tau)
                    ));
                }
                s.vertical = Vertical::Damped {
                    time_constant_s: tau,
                };
            }
        }
        if let Some(ie) = &self.initial_error {
            // Initial errors a navigator can start from: a misalignment up to 180° (648 000″), a velocity
            // error up to 1000 m/s, a position error up to 100 km.
            for (key, v, limit) in [
                ("attitude_arcsec", ie.attitude_arcsec, 648_000.0),
                ("velocity_mps", ie.velocity_mps, 1000.0),
                ("position_m", ie.position_m, 100_000.0),
            ] {
                if let Some(a) = v {
                    if a.iter().any(|x| !x.is_finite()) {
                        return Err(format!(
                            "[nav.initial_error] `{key}` holds a non-finite number; allowed: finite [E, N, U]"
                        ));
                    }
                    if let Some(x) = a.iter().find(|x| x.abs() > limit) {
                        return Err(format!(
                            "[nav.initial_error] `{key}` holds {}; allowed: each of [E, N, U] within ±{limit}",
                            crate::names::shown_number(*x)
                        ));
                    }
                }
            }
            s.initial_error = InitialError {
                attitude_arcsec: ie.attitude_arcsec.unwrap_or_default(),
                velocity_mps: ie.velocity_mps.unwrap_or_default(),
                position_m: ie.position_m.unwrap_or_default(),
            };
        }
        Ok(s)
    }
}
