//! Named 2×2 tensor algebra on nalgebra's fixed-size types (theory §2.1).
//!
//! The limit-state stress `sigma = p (I + sin(phi) R(2 psi))` with the reflection
//! `R(a) = [[cos a, sin a], [sin a, -cos a]]`, tractions on a plane, unit vectors and
//! rotations by an angle, and 2×2 solves that refuse a (nearly) singular matrix. Every
//! operation evaluates its entries in one fixed order, so the stages that use it give the
//! same bits wherever they are called from.

use nalgebra::{Matrix2, Vector2};

/// A 2×2 tensor (the stress, a rotation, a small linear system).
pub type Tensor2 = Matrix2<f64>;
/// A 2-vector (a point, a direction, a force).
pub type Vec2 = Vector2<f64>;

/// The unit vector at angle `a` (rad) from `+x`, anticlockwise: `(cos a, sin a)`.
#[inline]
pub fn unit(a: f64) -> Vec2 {
    let (s, c) = a.sin_cos();
    Vec2::new(c, s)
}

/// `v` turned by +90°: `(-v_y, v_x)` (a plane's tangent from its normal).
#[inline]
pub fn perp(v: &Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// The rotation by `a` (rad), anticlockwise: `[[cos a, -sin a], [sin a, cos a]]`.
#[inline]
pub fn rotation(a: f64) -> Tensor2 {
    let (s, c) = a.sin_cos();
    Tensor2::new(c, -s, s, c)
}

/// `v` rotated by `a` (rad), anticlockwise.
#[inline]
pub fn rotate(v: &Vec2, a: f64) -> Vec2 {
    rotation(a) * v
}

/// The reflection `R(a) = [[cos a, sin a], [sin a, -cos a]]` in the line at angle `a/2`.
#[inline]
pub fn reflection(a: f64) -> Tensor2 {
    let (s, c) = a.sin_cos();
    Tensor2::new(c, s, s, -c)
}

/// The limit-state stress `sigma = p (I + s R(2 psi))` of theory §2.1 (`s = sin phi`,
/// `psi` the major principal direction from `+x`), compression positive:
/// `sigma_xx = p (1 + s cos 2psi)`, `sigma_yy = p (1 - s cos 2psi)`, `sigma_xy = p s sin 2psi`.
#[inline]
pub fn limit_stress(p: f64, s: f64, psi: f64) -> Tensor2 {
    let (s2, c2) = (2.0 * psi).sin_cos();
    let xy = p * s * s2;
    Tensor2::new(p * (1.0 + s * c2), xy, xy, p * (1.0 - s * c2))
}

/// `(sigma_xx, sigma_yy, sigma_xy)` of a symmetric tensor.
#[inline]
pub fn components(sigma: &Tensor2) -> (f64, f64, f64) {
    (sigma[(0, 0)], sigma[(1, 1)], sigma[(0, 1)])
}

/// The traction `sigma n` on a plane of unit normal `n`.
#[inline]
pub fn traction(sigma: &Tensor2, n: &Vec2) -> Vec2 {
    sigma * n
}

/// `sigma_n / p = 1 + s cos 2(psi - theta)` on the plane whose normal is at `theta` (rad)
/// for the limit state of major direction `psi` (theory §2.1, Mohr's circle).
#[inline]
pub fn normal_ratio(s: f64, psi: f64, theta: f64) -> f64 {
    1.0 + s * (2.0 * (psi - theta)).cos()
}

/// `(sigma_n, tau)` on the plane whose normal is at `theta` (rad), `tau = t·sigma·n` with
/// `t` the normal turned by +90°: `(p (1 + s cos 2(psi - theta)), p s sin 2(psi - theta))`.
#[inline]
pub fn plane_tractions(p: f64, s: f64, psi: f64, theta: f64) -> (f64, f64) {
    let d = 2.0 * (psi - theta);
    (p * (1.0 + s * d.cos()), p * s * d.sin())
}

/// The major principal direction of a symmetric tensor, `psi = atan2(2 sigma_xy,
/// sigma_xx - sigma_yy) / 2` (rad, in `(-pi/2, pi/2]`).
#[inline]
pub fn principal_angle(sigma: &Tensor2) -> f64 {
    let (xx, yy, xy) = components(sigma);
    0.5 * (2.0 * xy).atan2(xx - yy)
}

/// The determinant `a d - b c` of `[[a, b], [c, d]]`.
#[inline]
pub fn det(m: &Tensor2) -> f64 {
    m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)]
}

/// Solves `m x = b` by Cramer's rule, or `None` when `|det m|` is not above `min_det`
/// (singular, nearly so, or not finite).
#[inline]
pub fn solve2(m: &Tensor2, b: &Vec2, min_det: f64) -> Option<Vec2> {
    let det = det(m);
    if !(det.abs() > min_det && det.is_finite()) {
        return None;
    }
    let (m00, m01, m10, m11) = (m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]);
    Some(Vec2::new((b.x * m11 - m01 * b.y) / det, (m00 * b.y - b.x * m10) / det))
}

/// Where the lines `a + s ua` and `b + t ub` meet: `(s, t)`, or `None` when they are
/// parallel to within `min_det` (`|ua × ub| <= min_det`).
#[inline]
pub fn ray_intersection(a: &Vec2, ua: &Vec2, b: &Vec2, ub: &Vec2, min_det: f64) -> Option<Vec2> {
    solve2(&Tensor2::from_columns(&[*ua, -ub]), &(b - a), min_det)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limit_stress_principal_values_and_direction() {
        let (p, s, psi) = (2.5, 0.5, 0.3);
        let sig = limit_stress(p, s, psi);
        // (cos psi, sin psi) is the major direction with eigenvalue p (1 + s)
        let e = unit(psi);
        assert!((sig * e - e * (p * (1.0 + s))).norm() < 1e-14);
        let m = perp(&e);
        assert!((sig * m - m * (p * (1.0 - s))).norm() < 1e-14);
        assert!((principal_angle(&sig) - psi).abs() < 1e-14);
        // the same as p (I + s R(2 psi)) built from the named parts
        assert!((sig - (Tensor2::identity() + reflection(2.0 * psi) * s) * p).norm() < 1e-14);
        // tractions on a plane agree with the tensor
        let th = 1.1;
        let n = unit(th);
        let tr = traction(&sig, &n);
        let (sn, tau) = plane_tractions(p, s, psi, th);
        assert!((tr.dot(&n) - sn).abs() < 1e-14 && (tr.dot(&perp(&n)) - tau).abs() < 1e-14);
        assert!((normal_ratio(s, psi, th) * p - sn).abs() < 1e-14);
    }

    #[test]
    fn rotations_and_solves() {
        let v = Vec2::new(1.0, 2.0);
        assert!((rotate(&v, 0.7) - rotation(0.7) * v).norm() == 0.0);
        assert!((rotate(&rotate(&v, 0.7), -0.7) - v).norm() < 1e-15);
        assert!((rotate(&Vec2::new(1.0, 0.0), 0.4) - unit(0.4)).norm() < 1e-16);
        let m = Tensor2::new(2.0, 1.0, 1.0, 3.0);
        let x = solve2(&m, &Vec2::new(3.0, 5.0), 1e-12).unwrap();
        assert!((m * x - Vec2::new(3.0, 5.0)).norm() < 1e-15);
        assert!(solve2(&Tensor2::new(1.0, 2.0, 2.0, 4.0), &v, 1e-12).is_none());
        assert!(solve2(&Tensor2::new(f64::NAN, 0.0, 0.0, 1.0), &v, 0.0).is_none());
        assert!(solve2(&Tensor2::new(f64::INFINITY, 0.0, 0.0, 1.0), &v, 0.0).is_none());
        // two lines through the origin and (2, 0) at ±45° meet at (1, 1)
        let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0));
        let st =
            ray_intersection(&a, &unit(0.25 * std::f64::consts::PI), &b, &unit(0.75 * std::f64::consts::PI), 1e-12)
                .unwrap();
        assert!((a + unit(0.25 * std::f64::consts::PI) * st.x - Vec2::new(1.0, 1.0)).norm() < 1e-15);
        assert!((b + unit(0.75 * std::f64::consts::PI) * st.y - Vec2::new(1.0, 1.0)).norm() < 1e-15);
        assert!(ray_intersection(&a, &unit(0.3), &b, &unit(0.3), 1e-12).is_none());
    }
}
