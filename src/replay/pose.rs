//! The rover's pose between samples, as the page computes it: the centre by cubic Hermite
//! from the velocities `ṙ_s`, the attitudes by slerp, the rest linearly.

use super::data::ReplaySample;
use tumbleweed_runtime::nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// Where the rover is and how it is turned at one instant.
#[derive(Debug, Clone, Copy)]
pub struct Pose {
    pub r_s: [f64; 3],
    pub r_w: [f64; 3],
    /// Body-to-inertial rotation of the sphere, `C_siᵀ`.
    pub sphere: Matrix3<f64>,
    /// Body-to-inertial rotation of the pendulum, `C_piᵀ = C_siᵀ C_psᵀ`.
    pub pendulum: Matrix3<f64>,
    pub speed: f64,
    pub roll_deg: f64,
    pub swing_deg: f64,
}

/// `(ε, η)` scalar last → nalgebra's unit quaternion of the same rotation `C(q)ᵀ`.
fn unit(q: [f64; 4]) -> UnitQuaternion<f64> {
    // C(q) = 1 + 2ε×ε× − 2ηε× is the transpose of the usual active rotation of (η, ε).
    UnitQuaternion::from_quaternion(tumbleweed_runtime::nalgebra::Quaternion::new(
        q[3], q[0], q[1], q[2],
    ))
}

impl Pose {
    /// The pose at `t` (clamped to the samples' span). `samples` must not be empty.
    pub fn at(samples: &[ReplaySample], t: f64) -> Pose {
        let i = samples.partition_point(|s| s.t <= t).saturating_sub(1);
        let j = (i + 1).min(samples.len() - 1);
        let (a, b) = (&samples[i], &samples[j]);
        let h = b.t - a.t;
        let s = if h > 0.0 {
            ((t - a.t) / h).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let lerp = |x: f64, y: f64| x + (y - x) * s;
        let (va, vb) = (a.r_s_dot(), b.r_s_dot());
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        let r_s =
            [0, 1, 2].map(|k| h00 * a.r_s[k] + h10 * h * va[k] + h01 * b.r_s[k] + h11 * h * vb[k]);
        let r_w = [0, 1, 2].map(|k| lerp(a.r_w[k], b.r_w[k]));
        let q = unit(a.q_si).slerp(&unit(b.q_si), s);
        let hinge = |q: [f64; 2]| unit([0.0, q[0], 0.0, q[1]]);
        let qp = hinge(a.q_ps).slerp(&hinge(b.q_ps), s);
        let sphere = q.to_rotation_matrix().into_inner();
        Pose {
            r_s,
            r_w,
            sphere,
            pendulum: sphere * qp.to_rotation_matrix().into_inner(),
            speed: lerp(a.speed, b.speed),
            roll_deg: lerp(a.roll_deg, b.roll_deg),
            swing_deg: lerp(a.swing_deg, b.swing_deg),
        }
    }

    /// The sphere's axis s2 in F_i.
    pub fn s2(&self) -> [f64; 3] {
        let c = self.sphere.column(1);
        [c.x, c.y, c.z]
    }

    /// The pendulum's axis p3 in F_i (the rod hangs along −p3).
    pub fn p3(&self) -> [f64; 3] {
        let c = self.pendulum.column(2);
        [c.x, c.y, c.z]
    }

    /// Segments of the shell's 12 meridians (through ±s2) and 3 parallels, radius `r`.
    pub fn meridians(&self, r: f64) -> Vec<[[f64; 3]; 2]> {
        const N: usize = 32;
        let point = |th: f64, ph: f64| {
            let p =
                self.sphere * Vector3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin()) * r;
            [self.r_s[0] + p.x, self.r_s[1] + p.y, self.r_s[2] + p.z]
        };
        let pi = std::f64::consts::PI;
        let mut out = Vec::with_capacity(15 * N);
        for m in 0..12 {
            let ph = pi * m as f64 / 6.0;
            for k in 0..N {
                out.push([
                    point(pi * k as f64 / N as f64, ph),
                    point(pi * (k + 1) as f64 / N as f64, ph),
                ]);
            }
        }
        for th in [pi / 4.0, pi / 2.0, 3.0 * pi / 4.0] {
            for k in 0..N {
                let ph = |k: usize| 2.0 * pi * k as f64 / N as f64;
                out.push([point(th, ph(k)), point(th, ph(k + 1))]);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tumbleweed_runtime::kinematics::dcm;
    use tumbleweed_runtime::nalgebra::Vector4;

    /// `C(q)ᵀ`, as SPEC §1 defines `C`.
    fn body_to_inertial(q: [f64; 4]) -> Matrix3<f64> {
        dcm(&Vector4::from(q)).transpose()
    }

    fn sample(t: f64, q: [f64; 4], theta: f64) -> ReplaySample {
        ReplaySample {
            t,
            r_s: [t, 0.0, 1.0],
            q_si: q,
            q_ps: [(theta / 2.0).sin(), (theta / 2.0).cos()],
            omega_s: [0.0, 1.0, 0.0],
            ..Default::default()
        }
    }

    #[test]
    fn pose_at_a_sample_is_the_sample_with_the_spec_rotations() {
        let q = [0.1f64, -0.3, 0.5, 0.0];
        let n = (q.iter().map(|v| v * v).sum::<f64>() + 0.64).sqrt();
        let q = [q[0] / n, q[1] / n, q[2] / n, 0.8 / n];
        let theta = 0.7;
        let s = [sample(0.0, q, theta), sample(1.0, q, theta)];
        let p = Pose::at(&s, 0.0);
        assert!((p.sphere - body_to_inertial(q)).norm() < 1e-12);
        // C_pi = C_ps C_si, so the pendulum's body-to-inertial rotation is C_siᵀ C_psᵀ.
        let c_ps = tumbleweed_runtime::kinematics::hinge_dcm(
            &tumbleweed_runtime::nalgebra::Vector2::from(s[0].q_ps),
        );
        let want = (c_ps * dcm(&Vector4::from(q))).transpose();
        assert!((p.pendulum - want).norm() < 1e-12);
    }

    #[test]
    fn hermite_follows_the_rolling_velocity() {
        // Rolling about e2 at 1 rad/s on flat ground with r = 1: ṙ_s = e1, so positions
        // t e1 are reproduced exactly between samples a second apart.
        let id = [0.0, 0.0, 0.0, 1.0];
        let s = [
            ReplaySample {
                r_w: [0.0, 0.0, 0.0],
                ..sample(0.0, id, 0.0)
            },
            ReplaySample {
                r_w: [1.0, 0.0, 0.0],
                ..sample(1.0, id, 0.0)
            },
        ];
        let p = Pose::at(&s, 0.25);
        assert!(
            (p.r_s[0] - 0.25).abs() < 1e-12 && (p.r_s[2] - 1.0).abs() < 1e-12,
            "{:?}",
            p.r_s
        );
        // Past the end: the last sample.
        assert_eq!(Pose::at(&s, 5.0).r_s, s[1].r_s);
    }
}
