//! Polynomial root finders used by the analytic shapes.

/// Real roots of `a t^2 + b t + c = 0` in ascending order, using the numerically stable
/// form that avoids cancellation between `-b` and the square root.
#[inline]
pub fn solve_quadratic(a: f32, b: f32, c: f32) -> Option<(f32, f32)> {
    if a == 0.0 {
        if b == 0.0 {
            return None;
        }
        let t = -c / b;
        return Some((t, t));
    }
    let disc = (b as f64) * (b as f64) - 4.0 * (a as f64) * (c as f64);
    if disc < 0.0 {
        return None;
    }
    let root = disc.sqrt() as f32;
    let q = if b < 0.0 { -0.5 * (b - root) } else { -0.5 * (b + root) };
    let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_roots() {
        let (a, b) = solve_quadratic(1.0, -3.0, 2.0).unwrap();
        assert!((a - 1.0).abs() < 1e-6 && (b - 2.0).abs() < 1e-6);
        assert!(solve_quadratic(1.0, 0.0, 1.0).is_none());
        // cancellation-prone case: roots 1e-4 and 1e4
        let (a, b) = solve_quadratic(1.0, -(1e4 + 1e-4), 1.0).unwrap();
        assert!((a - 1e-4).abs() / 1e-4 < 1e-4 && (b - 1e4).abs() / 1e4 < 1e-6);
    }
}
