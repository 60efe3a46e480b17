//! The sensor error model in SI units (paper eqs. 16–17 and the terms named in `docs/imu-errors.md`).

use nalgebra::Matrix3;

/// Error parameters of one sensor triad (gyros or accelerometers), per axis x, y, z, in SI units.
///
/// Units are those of the sensor's output rate q: rad/s for gyros, m/s² for accelerometers.
#[derive(Debug, Clone, PartialEq)]
pub struct TriadErrors {
    /// Constant bias [q].
    pub bias: [f64; 3],
    /// σ of the turn-on bias, a random constant drawn once per run [q].
    pub turn_on_sigma: [f64; 3],
    /// Scale-factor error [-] (1e-6 per ppm).
    pub scale: [f64; 3],
    /// σ of the turn-on scale-factor error, a random constant drawn once per run and added to `scale`
    /// [-]: what a unit's data sheet gives as scale-factor repeatability, and what a filter that
    /// estimates scale factors needs for an honest Monte Carlo (a fixed scale error is the same in every
    /// run, so no ensemble can test a σ against it).
    pub turn_on_scale_sigma: [f64; 3],
    /// Misalignment / cross-coupling [rad]: xy, xz, yx, yz, zx, zy; "xy" is the part of the y input
    /// that the x axis senses.
    pub misalign: [f64; 6],
    /// White noise density [q·√s] (ARW in rad/√s, VRW in m/s/√s).
    pub white: [f64; 3],
    /// σ of the first-order Gauss–Markov bias (bias instability) [q].
    pub gm_sigma: [f64; 3],
    /// Correlation time of the Gauss–Markov bias [s].
    pub gm_tau: [f64; 3],
    /// Random-walk density of the bias [q/√s] (rate random walk, acceleration random walk).
    pub random_walk: [f64; 3],
    /// Quantization step of the increments [q·s] (rad or m/s); 0 = none.
    pub lsb: [f64; 3],
    /// Measurement range: |rate| above this is clipped [q]; infinite = none.
    pub range: [f64; 3],
}

impl Default for TriadErrors {
    fn default() -> Self {
        Self {
            bias: [0.0; 3],
            turn_on_sigma: [0.0; 3],
            scale: [0.0; 3],
            turn_on_scale_sigma: [0.0; 3],
            misalign: [0.0; 6],
            white: [0.0; 3],
            gm_sigma: [0.0; 3],
            gm_tau: [100.0; 3],
            random_walk: [0.0; 3],
            lsb: [0.0; 3],
            range: [f64::INFINITY; 3],
        }
    }
}

impl TriadErrors {
    /// I + S + M: the matrix that maps the true input to the sensed one before biases and noise.
    pub fn scale_misalign_matrix(&self) -> Matrix3<f64> {
        let (s, m) = (&self.scale, &self.misalign);
        Matrix3::new(
            1.0 + s[0],
            m[0],
            m[1],
            m[2],
            1.0 + s[1],
            m[3],
            m[4],
            m[5],
            1.0 + s[2],
        )
    }

    /// True when the triad adds no error at all.
    pub fn is_ideal(&self) -> bool {
        let zero = |a: &[f64]| a.iter().all(|&x| x == 0.0);
        zero(&self.bias)
            && zero(&self.turn_on_sigma)
            && zero(&self.scale)
            && zero(&self.turn_on_scale_sigma)
            && zero(&self.misalign)
            && zero(&self.white)
            && zero(&self.gm_sigma)
            && zero(&self.random_walk)
            && zero(&self.lsb)
            && self.range.iter().all(|r| r.is_infinite())
    }
}

/// The full IMU error model.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ImuErrorModel {
    /// Gyro errors (rates in rad/s).
    pub gyro: TriadErrors,
    /// Accelerometer errors (specific force in m/s²).
    pub accel: TriadErrors,
    /// Gyro g-sensitivity [rad/s per m/s²]: the gyro rate error is G·f (f the true specific force).
    pub g_sensitivity: Matrix3<f64>,
}

impl ImuErrorModel {
    /// True when the model adds no error (the output equals the ideal increments).
    pub fn is_ideal(&self) -> bool {
        self.gyro.is_ideal() && self.accel.is_ideal() && self.g_sensitivity == Matrix3::zeros()
    }
}
