//! Named sensor grades with numbers from real data sheets (`docs/imu-errors.md` gives the sources).
//!
//! Data sheets quote a bias repeatability (the turn-on bias, used here as its 1σ), an in-run bias
//! stability (used as the σ of a first-order Gauss–Markov bias; data sheets give no correlation time, so
//! 100 s is assumed, as NaveGo does), noise densities and ranges. Tolerances of scale factor and
//! misalignment describe a population, not one unit, so presets leave these deterministic terms at 0: set
//! them per unit with `scale_ppm` and `misalign_arcsec`.

use super::model::ImuErrorModel;
use super::units::*;
use crate::names::Named;
use nalgebra::Matrix3;

/// A named sensor grade.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// No errors at all.
    Ideal,
    /// MEMS consumer grade: InvenSense MPU-6050 (PS-MPU-6000A-00 rev. 3.4).
    Consumer,
    /// MEMS industrial grade: Analog Devices ADIS16488A.
    Industrial,
    /// Tactical grade: Safran (Sensonor) STIM300.
    Tactical,
    /// Navigation grade (ring-laser gyros): Honeywell HG9900.
    Navigation,
    /// Exactly the paper's Table 1.
    Paper,
}

/// The presets by name, in the order the docs list them.
impl Named for Preset {
    const ALL: &'static [(&'static str, Self)] = &[
        ("ideal", Preset::Ideal),
        ("consumer", Preset::Consumer),
        ("industrial", Preset::Industrial),
        ("tactical", Preset::Tactical),
        ("navigation", Preset::Navigation),
        ("paper", Preset::Paper),
    ];
}

fn all(v: f64) -> [f64; 3] {
    [v; 3]
}

impl Preset {
    /// The sensor the numbers come from.
    pub fn source(&self) -> &'static str {
        match self {
            Preset::Ideal => "no errors",
            Preset::Consumer => "InvenSense MPU-6050 data sheet (PS-MPU-6000A-00 rev. 3.4)",
            Preset::Industrial => "Analog Devices ADIS16488A data sheet",
            Preset::Tactical => "Safran Sensonor STIM300 data sheet",
            Preset::Navigation => "Honeywell HG9900 data sheet",
            Preset::Paper => "the paper's Table 1",
        }
    }

    /// The error model of this preset.
    pub fn model(&self) -> ImuErrorModel {
        let mut m = ImuErrorModel::default();
        let (g, a) = (&mut m.gyro, &mut m.accel);
        match self {
            Preset::Ideal => {}
            Preset::Consumer => {
                // Gyro: rate noise 0.005 °/s/√Hz; initial zero-rate output ±20 °/s; linear-acceleration
                // sensitivity 0.1 °/s/g; range ±2000 °/s. Accel: noise 400 µg/√Hz; zero-g ±50 mg (x, y),
                // ±80 mg (z); range ±16 g. No bias-stability figure is given.
                g.white = all(0.005 * DEG_PER_S);
                g.turn_on_sigma = all(20.0 * DEG_PER_S);
                g.range = all(2000.0 * DEG_PER_S);
                m.g_sensitivity = Matrix3::identity() * (0.1 * DEG_PER_S / G0);
                a.white = all(400.0 * MICRO_G);
                a.turn_on_sigma = [50.0 * MILLI_G, 50.0 * MILLI_G, 80.0 * MILLI_G];
                a.range = all(16.0 * G0);
            }
            Preset::Industrial => {
                // Gyro: in-run bias stability 5.1 °/h, ARW 0.26 °/√h, bias repeatability 0.2 °/s,
                // range ±450 °/s. Accel: in-run stability 0.07 mg, VRW 0.029 m/s/√h, repeatability 16 mg,
                // range ±18 g.
                g.gm_sigma = all(5.1 * DEG_PER_HOUR);
                g.white = all(0.26 * DEG_PER_SQRT_HOUR);
                g.turn_on_sigma = all(0.2 * DEG_PER_S);
                g.range = all(450.0 * DEG_PER_S);
                a.gm_sigma = all(0.07 * MILLI_G);
                a.white = all(0.029 * MPS_PER_SQRT_HOUR);
                a.turn_on_sigma = all(16.0 * MILLI_G);
                a.range = all(18.0 * G0);
            }
            Preset::Tactical => {
                // Gyro: bias instability 0.5 °/h, ARW 0.15 °/√h, bias run-to-run 4 °/h, g-sensitivity
                // 1 °/h/g, range ±400 °/s. Accel (10 g version): bias instability 0.05 mg, VRW
                // 0.07 m/s/√h, bias on/off repeatability 0.75 mg, range ±10 g.
                g.gm_sigma = all(0.5 * DEG_PER_HOUR);
                g.white = all(0.15 * DEG_PER_SQRT_HOUR);
                g.turn_on_sigma = all(4.0 * DEG_PER_HOUR);
                g.range = all(400.0 * DEG_PER_S);
                m.g_sensitivity = Matrix3::identity() * (DEG_PER_HOUR / G0);
                a.gm_sigma = all(0.05 * MILLI_G);
                a.white = all(0.07 * MPS_PER_SQRT_HOUR);
                a.turn_on_sigma = all(0.75 * MILLI_G);
                a.range = all(10.0 * G0);
            }
            Preset::Navigation => {
                // Gyro: bias 0.003 °/h, ARW 0.002 °/√h. Accel: bias 25 µg. (1σ values; no VRW given.)
                g.gm_sigma = all(0.003 * DEG_PER_HOUR);
                g.white = all(0.002 * DEG_PER_SQRT_HOUR);
                a.gm_sigma = all(25.0 * MICRO_G);
            }
            Preset::Paper => {
                // Table 1: gyro bias 0.85, −0.5, 0.75 °/h, random walk 0.1 °/√h; accel bias 1, 0.8, 1.2 mg,
                // random walk 0.1 mg/√Hz.
                g.bias = [
                    0.85 * DEG_PER_HOUR,
                    -0.5 * DEG_PER_HOUR,
                    0.75 * DEG_PER_HOUR,
                ];
                g.white = all(0.1 * DEG_PER_SQRT_HOUR);
                a.bias = [1.0 * MILLI_G, 0.8 * MILLI_G, 1.2 * MILLI_G];
                a.white = all(0.1 * MILLI_G);
            }
        }
        m
    }
}
