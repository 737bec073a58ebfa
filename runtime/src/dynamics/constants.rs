//! The constants of the right-hand side: what Eq. 28 needs of the rover and the environment
//! that does not change along a run, derived once.

use nalgebra::{Matrix3, RealField, Vector3};

use crate::environment::Environment;
use crate::kinematics::lit;
use crate::rover::RoverParams;

/// Constants of the right-hand side, derived once from the rover and the environment
/// ([`Dynamics::new`](super::Dynamics::new)): the total mass and its products, the drag
/// factor `½ ρ A C_d`, `r c_p`, and the constant part of `M̂`'s diagonal ([`mass_matrix`]).
///
/// [`mass_matrix`]: super::mass::mass_matrix
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Constants<T> {
    /// `m = m_S + m_P`, `m g`, `m r²`, `1/r`.
    pub m: T,
    pub mg: T,
    pub mr2: T,
    pub inv_r: T,
    /// `½ ρ A C_d`.
    pub drag: T,
    /// `r c_p` (F_p).
    pub rc_p: Vector3<T>,
    /// `m r² + J_s,ii`, with `J_p,22` added to the middle one (`J_ps,22 = J_p,22`).
    pub diag: Vector3<T>,
    /// `1/J_p,22`, the reciprocal of `M̂`'s constant `θ θ` pivot.
    pub inv_jp22: T,
    /// `c_p = c e3` and `J_s`, `J_p` diagonal, exactly (module documentation).
    pub axial: bool,
}

impl<T: RealField + Copy> Constants<T> {
    pub fn new(p: &RoverParams<T>, env: &Environment<T>) -> Self {
        let half = lit::<T>(0.5);
        let m = p.m_s + p.m_p;
        let mr2 = m * p.r * p.r;
        let (jp, js) = (&p.j_p, &p.j_s);
        let zero = T::zero();
        let off_diagonal_zero =
            |j: &Matrix3<T>| (0..3).all(|a| (0..3).all(|b| a == b || j[(a, b)] == zero));
        let axial =
            p.c_p.x == zero && p.c_p.y == zero && off_diagonal_zero(js) && off_diagonal_zero(jp);
        Constants {
            m,
            mg: m * env.g,
            mr2,
            inv_r: T::one() / p.r,
            drag: half * env.air_density * env.frontal_area * env.drag_coefficient,
            rc_p: p.c_p * p.r,
            diag: Vector3::new(
                mr2 + js[(0, 0)],
                mr2 + js[(1, 1)] + jp[(1, 1)],
                mr2 + js[(2, 2)],
            ),
            inv_jp22: T::one() / jp[(1, 1)],
            axial,
        }
    }
}
