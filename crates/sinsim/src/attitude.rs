//! Attitude representations and conversions: Euler angles, direction cosine matrices, quaternions and
//! rotation vectors, in the paper's (and PSINS's) convention.
//!
//! - Euler angles: pitch θ (nose up +), roll γ (right wing down +), yaw ψ (counter-clockwise from North +).
//! - C^n_b = Rz(ψ)·Rx(θ)·Ry(γ); back: θ = asin(C32), γ = atan2(−C31, C33), ψ = atan2(−C12, C22).
//! - Euler-rate kinematics: ω^b_nb = Ry(γ)ᵀ·([θ̇,0,0]ᵀ + Rx(θ)ᵀ·[0,0,ψ̇]ᵀ) + [0,γ̇,0]ᵀ.
//! - Quaternions: scalar first, Hamilton product, q^n_b rotates body vectors into n.
//!
//! Source: `docs/conventions.md`, "Frames and attitude".

use crate::frames::{BodyVec, Cnb, Dcm};
use core::f64::consts::{PI, TAU};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// Euler angles [rad] in the PSINS order: pitch θ, roll γ, yaw ψ.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Euler {
    /// Pitch θ [rad], nose up positive, in [−π/2, π/2].
    pub pitch: f64,
    /// Roll γ [rad], right wing down positive.
    pub roll: f64,
    /// Yaw ψ [rad], counter-clockwise from North positive (yaw = −heading).
    pub yaw: f64,
}

/// Rates of the Euler angles [rad/s]: [θ̇, γ̇, ψ̇].
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct EulerRates {
    /// Pitch rate θ̇ [rad/s].
    pub pitch: f64,
    /// Roll rate γ̇ [rad/s].
    pub roll: f64,
    /// Yaw rate ψ̇ [rad/s].
    pub yaw: f64,
}

/// Sines and cosines of a set of Euler angles, shared by the matrix and the kinematics.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct EulerTrig {
    sp: f64,
    cp: f64,
    sr: f64,
    cr: f64,
    sy: f64,
    cy: f64,
}

impl EulerTrig {
    /// Evaluates the six sines and cosines.
    #[inline]
    pub fn new(e: &Euler) -> Self {
        let (sp, cp) = e.pitch.sin_cos();
        let (sr, cr) = e.roll.sin_cos();
        let (sy, cy) = e.yaw.sin_cos();
        Self {
            sp,
            cp,
            sr,
            cr,
            sy,
            cy,
        }
    }

    /// Sines and cosines of `e`, taking those of `base` for each angle whose rate is zero (so `e` has the
    /// base's value there): a phase with one moving angle costs one `sin_cos` instead of three.
    #[inline]
    pub fn moved(base: &Self, e: &Euler, rates: &EulerRates) -> Self {
        let mut t = *base;
        if rates.pitch != 0.0 {
            (t.sp, t.cp) = e.pitch.sin_cos();
        }
        if rates.roll != 0.0 {
            (t.sr, t.cr) = e.roll.sin_cos();
        }
        if rates.yaw != 0.0 {
            (t.sy, t.cy) = e.yaw.sin_cos();
        }
        t
    }

    /// C^n_b = Rz(ψ)·Rx(θ)·Ry(γ).
    #[inline]
    pub fn cnb(&self) -> Cnb {
        let Self {
            sp,
            cp,
            sr,
            cr,
            sy,
            cy,
        } = *self;
        Dcm::from_matrix_unchecked(Matrix3::new(
            cy * cr - sy * sp * sr,
            -sy * cp,
            cy * sr + sy * sp * cr,
            sy * cr + cy * sp * sr,
            cy * cp,
            sy * sr - cy * sp * cr,
            -cp * sr,
            sp,
            cp * cr,
        ))
    }

    /// ω^b_nb from Euler rates: [cγ θ̇ − sγ cθ ψ̇, γ̇ + sθ ψ̇, sγ θ̇ + cγ cθ ψ̇].
    #[inline]
    pub fn body_rate(&self, r: &EulerRates) -> BodyVec {
        BodyVec::new(
            self.cr * r.pitch - self.sr * self.cp * r.yaw,
            r.roll + self.sp * r.yaw,
            self.sr * r.pitch + self.cr * self.cp * r.yaw,
        )
    }

    /// The unit vector of the body's forward axis in n: C^n_b·[0,1,0] = [−sψ cθ, cψ cθ, sθ].
    #[inline]
    pub fn forward_n(&self) -> [f64; 3] {
        [-self.sy * self.cp, self.cy * self.cp, self.sp]
    }

    /// Derivatives of [`forward_n`](Self::forward_n) with respect to pitch and yaw.
    #[inline]
    pub fn forward_n_partials(&self) -> ([f64; 3], [f64; 3]) {
        (
            [self.sy * self.sp, -self.cy * self.sp, self.cp],
            [-self.cy * self.cp, -self.sy * self.cp, 0.0],
        )
    }
}

impl Euler {
    /// Euler angles from radians.
    pub const fn new(pitch: f64, roll: f64, yaw: f64) -> Self {
        Self { pitch, roll, yaw }
    }

    /// Euler angles from degrees.
    pub fn from_degrees(pitch: f64, roll: f64, yaw: f64) -> Self {
        Self::new(pitch.to_radians(), roll.to_radians(), yaw.to_radians())
    }

    /// [pitch, roll, yaw] in degrees, roll and yaw wrapped to (−180°, 180°].
    pub fn to_degrees_wrapped(&self) -> [f64; 3] {
        [
            self.pitch.to_degrees(),
            wrap_pi(self.roll).to_degrees(),
            wrap_pi(self.yaw).to_degrees(),
        ]
    }

    /// C^n_b for these angles.
    pub fn to_dcm(&self) -> Cnb {
        EulerTrig::new(self).cnb()
    }

    /// Euler angles of a C^n_b. At |θ| = 90° (C32 = ±1) roll and yaw are not separable: the roll is set to 0
    /// and the whole rotation about the vertical goes into yaw, so the result is finite and reproduces the matrix.
    pub fn from_dcm(c: &Cnb) -> Self {
        let m = c.matrix();
        let c32 = m[(2, 1)].clamp(-1.0, 1.0);
        let pitch = c32.asin();
        if c32.abs() > 1.0 - 1e-15 {
            // Gimbal lock: C = Rz(ψ)Rx(±90°)Ry(γ) only depends on ψ ± γ; take γ = 0.
            let yaw = m[(1, 0)].atan2(m[(0, 0)]);
            return Self::new(pitch, 0.0, yaw);
        }
        Self::new(
            pitch,
            (-m[(2, 0)]).atan2(m[(2, 2)]),
            (-m[(0, 1)]).atan2(m[(1, 1)]),
        )
    }

    /// The quaternion q^n_b for these angles.
    pub fn to_quaternion(&self) -> UnitQuaternion<f64> {
        dcm_to_quaternion(&self.to_dcm())
    }
}

/// Wraps an angle to (−π, π].
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    let w = a - TAU * ((a + PI) / TAU).floor();
    // `w` is now in [−π, π); move −π to +π so the range is (−π, π].
    if w <= -PI {
        w + TAU
    } else {
        w
    }
}

/// Wraps an angle to [0, 2π).
#[inline]
pub fn wrap_two_pi(a: f64) -> f64 {
    let w = a.rem_euclid(TAU);
    if w >= TAU {
        0.0
    } else {
        w
    }
}

/// The quaternion q^n_b of a direction cosine matrix C^n_b (Shepperd's method, robust for all rotations).
pub fn dcm_to_quaternion(c: &Cnb) -> UnitQuaternion<f64> {
    let r = nalgebra::Rotation3::from_matrix_unchecked(*c.matrix());
    UnitQuaternion::from_rotation_matrix(&r)
}

/// The direction cosine matrix C^n_b of a quaternion q^n_b.
pub fn quaternion_to_dcm(q: &UnitQuaternion<f64>) -> Cnb {
    Dcm::from_matrix_unchecked(*q.to_rotation_matrix().matrix())
}

/// The quaternion of a rotation vector φ (rotation by |φ| about φ/|φ|):
/// q = [cos(|φ|/2), sin(|φ|/2)/|φ|·φ], with Taylor series below |φ| = 0.1 (navigation steps).
pub fn rotation_vector_to_quaternion(phi: &Vector3<f64>) -> UnitQuaternion<f64> {
    let n2 = phi.norm_squared();
    let (c, s_over_n) = if n2 < 1e-2 {
        // cos(x/2) = Σ (−x²/4)^k/(2k)!, sin(x/2)/x = ½·Σ (−x²/4)^k/(2k+1)!, to k = 4: the first omitted
        // terms are below (0.05)¹⁰/10! ≈ 3e-20 here.
        let y = n2 / 4.0;
        (
            1.0 - y / 2.0 * (1.0 - y / 12.0 * (1.0 - y / 30.0 * (1.0 - y / 56.0))),
            0.5 * (1.0 - y / 6.0 * (1.0 - y / 20.0 * (1.0 - y / 42.0 * (1.0 - y / 72.0)))),
        )
    } else {
        let n = n2.sqrt();
        let (s, c) = (0.5 * n).sin_cos();
        (c, s / n)
    };
    UnitQuaternion::new_unchecked(Quaternion::new(
        c,
        s_over_n * phi.x,
        s_over_n * phi.y,
        s_over_n * phi.z,
    ))
}

/// The rotation vector of a quaternion (angle in [0, π]).
pub fn quaternion_to_rotation_vector(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    // Choose the representative with a non-negative scalar part so the angle is at most π.
    let q = if q.w < 0.0 {
        -q.into_inner()
    } else {
        q.into_inner()
    };
    let v = q.imag();
    let s = v.norm();
    if s < 1e-8 {
        // angle ≈ 2s, φ = v·angle/s ≈ 2v(1 + s²/6).
        return v * (2.0 + s * s / 3.0);
    }
    let angle = 2.0 * s.atan2(q.w);
    v * (angle / s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::Vector3;

    fn rx(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    }
    fn ry(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    }
    fn rz(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    #[test]
    fn dcm_is_rz_rx_ry() {
        // C^n_b = Rz(ψ)·Rx(θ)·Ry(γ), written out term by term in EulerTrig::cnb.
        let e = Euler::new(0.3, -1.1, 2.5);
        let direct = rz(e.yaw) * rx(e.pitch) * ry(e.roll);
        assert_relative_eq!(*e.to_dcm().matrix(), direct, epsilon = 1e-15);
    }

    #[test]
    fn sign_conventions() {
        // Yaw 90° (counter-clockwise) points the nose West.
        let c = Euler::from_degrees(0.0, 0.0, 90.0).to_dcm();
        let fwd = c * BodyVec::new(0.0, 1.0, 0.0);
        assert_relative_eq!(fwd.x(), -1.0, epsilon = 1e-15);
        // Positive roll puts the right wing (body x) down.
        let c = Euler::from_degrees(0.0, 30.0, 0.0).to_dcm();
        assert!((c * BodyVec::new(1.0, 0.0, 0.0)).z() < 0.0);
        // Positive pitch raises the nose.
        let c = Euler::from_degrees(10.0, 0.0, 0.0).to_dcm();
        assert!((c * BodyVec::new(0.0, 1.0, 0.0)).z() > 0.0);
    }

    #[test]
    fn euler_dcm_round_trip() {
        for &(p, r, y) in &[
            (0.3, -1.1, 2.5),
            (-1.2, 3.0, -3.0),
            (0.0, 0.0, 0.0),
            (1.5, 0.1, -0.2),
        ] {
            let e = Euler::new(p, r, y);
            let back = Euler::from_dcm(&e.to_dcm());
            assert_relative_eq!(back.pitch, p, epsilon = 1e-12);
            assert_relative_eq!(back.roll, r, epsilon = 1e-12);
            assert_relative_eq!(back.yaw, y, epsilon = 1e-12);
        }
        // At the singularity the matrix is still reproduced and nothing is NaN.
        let e = Euler::new(core::f64::consts::FRAC_PI_2, 0.4, 0.9);
        let back = Euler::from_dcm(&e.to_dcm());
        assert!(back.roll.is_finite() && back.yaw.is_finite());
        assert_relative_eq!(
            *back.to_dcm().matrix(),
            *e.to_dcm().matrix(),
            epsilon = 1e-12
        );
    }

    #[test]
    fn euler_rate_kinematics_match_dcm_derivative() {
        // Ċ^n_b = C^n_b·[ω^b_nb ×]: compare with a central difference of the matrix (independent of the
        // closed-form kinematic matrix).
        let e = Euler::new(0.4, -0.7, 1.9);
        let r = EulerRates {
            pitch: 0.3,
            roll: -0.8,
            yaw: 0.5,
        };
        let h = 1e-6;
        let at = |s: f64| {
            Euler::new(
                e.pitch + r.pitch * s,
                e.roll + r.roll * s,
                e.yaw + r.yaw * s,
            )
            .to_dcm()
            .matrix()
            .to_owned()
        };
        let cdot = (at(h) - at(-h)) / (2.0 * h);
        let skew = e.to_dcm().matrix().transpose() * cdot;
        let w = EulerTrig::new(&e).body_rate(&r);
        assert_relative_eq!(skew[(2, 1)], w.x(), epsilon = 1e-9);
        assert_relative_eq!(skew[(0, 2)], w.y(), epsilon = 1e-9);
        assert_relative_eq!(skew[(1, 0)], w.z(), epsilon = 1e-9);
    }

    #[test]
    fn quaternion_and_rotation_vector() {
        let e = Euler::new(0.2, 0.5, -2.0);
        let q = e.to_quaternion();
        assert_relative_eq!(
            *quaternion_to_dcm(&q).matrix(),
            *e.to_dcm().matrix(),
            epsilon = 1e-14
        );
        let phi = quaternion_to_rotation_vector(&q);
        let q2 = rotation_vector_to_quaternion(&phi);
        assert_relative_eq!(q2.into_inner(), q.into_inner(), epsilon = 1e-14);
        // Series branch agrees with the closed form up to the switch-over at |φ| = 0.1.
        for phi in [
            Vector3::new(0.05, -0.06, 0.05),
            Vector3::new(0.0577, 0.0577, 0.0577),
        ] {
            let a = rotation_vector_to_quaternion(&phi);
            let b = UnitQuaternion::from_scaled_axis(phi);
            assert_relative_eq!(a.into_inner(), b.into_inner(), epsilon = 2e-16);
        }
        let small = Vector3::new(3e-5, -6e-5, 5e-5);
        let a = rotation_vector_to_quaternion(&small);
        let b = UnitQuaternion::from_scaled_axis(small);
        assert_relative_eq!(a.into_inner(), b.into_inner(), epsilon = 1e-18);
        assert_relative_eq!(quaternion_to_rotation_vector(&a), small, epsilon = 1e-18);
    }

    #[test]
    fn wrapping() {
        assert_relative_eq!(wrap_pi(3.0 * PI), PI);
        assert_relative_eq!(wrap_pi(-PI), PI);
        assert_relative_eq!(wrap_pi(-0.5), -0.5);
        assert_relative_eq!(wrap_two_pi(-0.5), TAU - 0.5);
    }
}
