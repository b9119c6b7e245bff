//! Small f64 vector helpers on `[f64; 3]` (the hot loops avoid nalgebra's generic machinery
//! only for brevity; the arithmetic is the same).

pub(crate) type V3 = [f64; 3];

#[inline]
pub(crate) fn sub(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
pub(crate) fn add(a: &V3, b: &V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline]
pub(crate) fn scale(a: &V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline]
pub(crate) fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline]
pub(crate) fn cross(a: &V3, b: &V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
#[inline]
pub(crate) fn norm2(a: &V3) -> f64 {
    dot(a, a)
}
#[inline]
pub(crate) fn dist2(a: &V3, b: &V3) -> f64 {
    norm2(&sub(a, b))
}

/// Centre of the sphere of squared radius `rho2` through `a`, `b`, `c`, on the side the normal
/// `(b − a) × (c − a)` points to. `None` if the triangle is degenerate (relative test) or its
/// circumradius exceeds the radius (beyond a relative tolerance of 1e-12).
#[inline]
pub(crate) fn ball_center(a: &V3, b: &V3, c: &V3, rho2: f64) -> Option<V3> {
    let u = sub(b, a);
    let v = sub(c, a);
    let w = cross(&u, &v);
    let w2 = norm2(&w);
    let (u2, v2) = (norm2(&u), norm2(&v));
    if w2.is_nan() || w2 <= 1e-20 * u2 * v2 {
        return None;
    }
    let num = add(&scale(&cross(&v, &w), u2), &scale(&cross(&w, &u), v2));
    let cc = scale(&num, 0.5 / w2);
    let h2 = rho2 - norm2(&cc);
    if h2 < -1e-12 * rho2 {
        return None;
    }
    let h = h2.max(0.0).sqrt();
    Some(add(&add(a, &cc), &scale(&w, h / w2.sqrt())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ball_center_is_equidistant_and_on_the_normal_side() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let o = ball_center(&a, &b, &c, 1.0).unwrap();
        for p in [a, b, c] {
            assert!((dist2(&o, &p) - 1.0).abs() < 1e-14);
        }
        // circumcentre (0.5, 0.5, 0), h = sqrt(1 - 0.5).
        assert!((o[2] - 0.5f64.sqrt()).abs() < 1e-14 && (o[0] - 0.5).abs() < 1e-14);
        let o2 = ball_center(&a, &c, &b, 1.0).unwrap();
        assert!((o2[2] + 0.5f64.sqrt()).abs() < 1e-14);
        assert!(ball_center(&a, &b, &c, 0.49).is_none());
        assert!(ball_center(&a, &b, &[2.0, 0.0, 0.0], 10.0).is_none());
    }
}
