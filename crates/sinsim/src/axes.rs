//! Which way a sensor's axes point on the vehicle: the x, y and z of an IMU file as three directions of
//! sinsim's body frame (right, forward, up and their opposites).
//!
//! Real IMUs are mounted any way up, and their logs rarely say how; a file read with the wrong axes
//! navigates to nonsense without a word. The mapping is a signed permutation, so applying it is exact
//! (a sign and an order, no rounding), and it must be a rotation: a right-handed triad stays one, and a
//! "mapping" that mirrors the triad is a typo, refused.

use crate::frames::BodyVec;
use crate::names::Named;
use std::fmt;

/// One direction of the vehicle's body frame (right-forward-up).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisDir {
    /// +x of sinsim's body frame.
    Right,
    /// −x.
    Left,
    /// +y.
    Forward,
    /// −y.
    Backward,
    /// +z.
    Up,
    /// −z.
    Down,
}

impl Named for AxisDir {
    const ALL: &'static [(&'static str, Self)] = &[
        ("right", AxisDir::Right),
        ("left", AxisDir::Left),
        ("forward", AxisDir::Forward),
        ("backward", AxisDir::Backward),
        ("up", AxisDir::Up),
        ("down", AxisDir::Down),
    ];
}

impl AxisDir {
    /// The six directions.
    pub const ALL_DIRS: [AxisDir; 6] = [
        AxisDir::Right,
        AxisDir::Left,
        AxisDir::Forward,
        AxisDir::Backward,
        AxisDir::Up,
        AxisDir::Down,
    ];

    /// The body axis (0 right, 1 forward, 2 up) and the sign.
    pub fn axis_sign(self) -> (usize, f64) {
        match self {
            AxisDir::Right => (0, 1.0),
            AxisDir::Left => (0, -1.0),
            AxisDir::Forward => (1, 1.0),
            AxisDir::Backward => (1, -1.0),
            AxisDir::Up => (2, 1.0),
            AxisDir::Down => (2, -1.0),
        }
    }

    /// The direction along body axis `axis` (0 right, 1 forward, 2 up) with sign `positive`.
    pub fn of(axis: usize, positive: bool) -> Self {
        match (axis, positive) {
            (0, true) => AxisDir::Right,
            (0, false) => AxisDir::Left,
            (1, true) => AxisDir::Forward,
            (1, false) => AxisDir::Backward,
            (2, true) => AxisDir::Up,
            _ => AxisDir::Down,
        }
    }
}

/// Where a sensor's x, y and z point in the vehicle's body frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SensorAxes(pub [AxisDir; 3]);

impl SensorAxes {
    /// sinsim's own axes: x right, y forward, z up.
    pub const RFU: SensorAxes = SensorAxes([AxisDir::Right, AxisDir::Forward, AxisDir::Up]);
    /// The aerospace convention (KF-GINS, NaveGo): x forward, y right, z down.
    pub const FRD: SensorAxes = SensorAxes([AxisDir::Forward, AxisDir::Right, AxisDir::Down]);

    /// Three directions, checked: each body axis once, and a right-handed triad.
    pub fn new(dirs: [AxisDir; 3]) -> Result<Self, String> {
        let axes = dirs.map(|d| d.axis_sign().0);
        if axes[0] == axes[1] || axes[1] == axes[2] || axes[0] == axes[2] {
            return Err(format!(
                "{} names a body axis twice; each of right/left, forward/backward and up/down once",
                SensorAxes(dirs)
            ));
        }
        let s = SensorAxes(dirs);
        if s.determinant() < 0.0 {
            return Err(format!(
                "{s} is a left-handed triad (x × y would point opposite to z); an IMU's axes are \
                 right-handed: flip one of them"
            ));
        }
        Ok(s)
    }

    /// Parses `x,y,z` as three words of right, left, forward, backward, up, down (e.g.
    /// `right,backward,down`).
    pub fn parse(text: &str) -> Result<Self, String> {
        let words: Vec<&str> = text.split(',').map(str::trim).collect();
        if words.len() != 3 {
            return Err(format!(
                "`{text}`: expected three comma-separated directions for the sensor's x, y and z, each \
                 one of {}",
                AxisDir::allowed()
            ));
        }
        let mut dirs = [AxisDir::Right; 3];
        for (d, w) in dirs.iter_mut().zip(&words) {
            *d = AxisDir::from_name(&w.to_ascii_lowercase()).ok_or_else(|| {
                format!("`{w}` is not a direction; allowed: {}", AxisDir::allowed())
            })?;
        }
        Self::new(dirs)
    }

    /// The 3×3 matrix taking a vector in the sensor's axes to the body frame (columns: where the
    /// sensor's x, y, z point).
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        let mut m = [[0.0; 3]; 3];
        for (col, d) in self.0.iter().enumerate() {
            let (row, sign) = d.axis_sign();
            m[row][col] = sign;
        }
        m
    }

    fn determinant(&self) -> f64 {
        let m = self.matrix();
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    }

    /// A vector given in the sensor's axes, in the body frame (exact: signs and an order).
    pub fn to_body(&self, v: [f64; 3]) -> BodyVec {
        let mut out = [0.0; 3];
        for (i, d) in self.0.iter().enumerate() {
            let (row, sign) = d.axis_sign();
            out[row] = sign * v[i];
        }
        BodyVec::from_array(out)
    }

    /// A body-frame vector in the sensor's axes (the inverse of [`Self::to_body`]).
    pub fn from_body(&self, v: &BodyVec) -> [f64; 3] {
        let b = v.to_array();
        self.0.map(|d| {
            let (row, sign) = d.axis_sign();
            sign * b[row]
        })
    }

    /// The mapping that takes vectors already read with `assumed` axes to these: what applies when a
    /// reader resolved a file in its format's usual axes and the user says the file's axes are these.
    pub fn relative_to(&self, assumed: &SensorAxes) -> [[f64; 3]; 3] {
        let (a, u) = (assumed.matrix(), self.matrix());
        // M = U · Aᵀ.
        let mut m = [[0.0; 3]; 3];
        for (i, row) in m.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = (0..3).map(|k| u[i][k] * a[j][k]).sum();
            }
        }
        m
    }
}

impl fmt::Display for SensorAxes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{},{},{}",
            self.0[0].name(),
            self.0[1].name(),
            self.0[2].name()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_become_a_rotation() {
        let a = SensorAxes::parse("right,backward,down").unwrap();
        // x right, y backward, z down: a rotation of π about x.
        assert_eq!(a.to_body([1.0, 2.0, 3.0]).to_array(), [1.0, -2.0, -3.0]);
        assert_eq!(a.from_body(&a.to_body([1.0, 2.0, 3.0])), [1.0, 2.0, 3.0]);
        let frd = SensorAxes::FRD;
        assert_eq!(frd.to_body([1.0, 2.0, 3.0]).to_array(), [2.0, 1.0, -3.0]);
        assert!(SensorAxes::parse("right,forward,down")
            .unwrap_err()
            .contains("left-handed"));
        assert!(SensorAxes::parse("up,forward,down")
            .unwrap_err()
            .contains("twice"));
        assert!(SensorAxes::parse("right,forward")
            .unwrap_err()
            .contains("three"));
        assert!(SensorAxes::parse("east,forward,up")
            .unwrap_err()
            .contains("allowed: right, left"));
        // Every one of the 24 rotations parses from its own name.
        let mut n = 0;
        for x in AxisDir::ALL {
            for y in AxisDir::ALL {
                for z in AxisDir::ALL {
                    if let Ok(s) = SensorAxes::new([x.1, y.1, z.1]) {
                        assert_eq!(SensorAxes::parse(&s.to_string()), Ok(s));
                        n += 1;
                    }
                }
            }
        }
        assert_eq!(n, 24);
    }

    #[test]
    fn relative_mapping_composes() {
        // A file read as FRD whose axes are really right,backward,down.
        let user = SensorAxes::parse("right,backward,down").unwrap();
        let m = user.relative_to(&SensorAxes::FRD);
        let raw = [1.0, 2.0, 3.0];
        let assumed = SensorAxes::FRD.to_body(raw).to_array();
        let mapped: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|k| m[i][k] * assumed[k]).sum())
            .collect();
        assert_eq!(mapped, user.to_body(raw).to_array().to_vec());
    }
}
