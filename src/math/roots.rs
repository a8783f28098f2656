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

/// Real roots of `a x^2 + b x + c = 0` in ascending order, in `f64`; the same stable form as
/// [`solve_quadratic`] for the callers that already work in double precision.
#[inline]
pub fn solve_quadratic_f64(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    if a == 0.0 {
        if b == 0.0 {
            return None;
        }
        let t = -c / b;
        return Some((t, t));
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let q = -0.5 * (b + disc.sqrt().copysign(b));
    let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
}

/// The smallest root in `(lo, hi]` of the monic quartic `x^4 + c3 x^3 + c2 x^2 + c1 x + c0`;
/// `lo` and `hi` must be finite.
///
/// Closed-form quartic solvers (Ferrari, Descartes) lose the pair of roots near a double
/// root to rounding, which is exactly what a ray grazing a torus produces, so this never
/// forms the roots algebraically. Instead it splits the interval where the sign of each
/// derivative is known: the roots of `p''` (a quadratic) leave pieces with at most one
/// extremum of `p`, so a root exists in a piece iff `p` changes sign between its ends or
/// between an end and that extremum, and each root is then a bracketed Halley iteration.
/// Whether a root exists therefore rests only on the sign of `p` evaluated directly, which is
/// as accurate as the coefficients. The walk runs in increasing `x` and stops at the first
/// root, so usually only one or two pieces are examined and the extremum is only located
/// when `p` keeps its sign at both ends of a piece but heads towards zero.
pub fn first_quartic_root_in(c3: f64, c2: f64, c1: f64, c0: f64, lo: f64, hi: f64) -> Option<f64> {
    debug_assert!(lo.is_finite() && hi.is_finite());
    if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
        return None;
    }
    let p = |x: f64| {
        let f = (((x + c3) * x + c2) * x + c1) * x + c0;
        let df = ((4.0 * x + 3.0 * c3) * x + 2.0 * c2) * x + c1;
        (f, df, (12.0 * x + 6.0 * c3) * x + 2.0 * c2)
    };
    let dp = |x: f64| {
        let f = ((4.0 * x + 3.0 * c3) * x + 2.0 * c2) * x + c1;
        (f, (12.0 * x + 6.0 * c3) * x + 2.0 * c2, 24.0 * x + 6.0 * c3)
    };
    // The stopping step: once the iteration converges superlinearly a step of 1e-9 leaves
    // an error far below it. The extremum only decides the sign of `p` there, and an error
    // `δ` in it moves `p` by O(δ²), so it needs much less.
    let scale = 1.0 + lo.abs().max(hi.abs());
    let (tol, tol_extremum) = (1e-9 * scale, 1e-6 * scale);

    // Piece ends: the inflection points of `p` inside the interval, then `hi`.
    let mut ends = [hi; 3];
    let mut n = 0;
    if let Some((a, b)) = solve_quadratic_f64(6.0, 3.0 * c3, c2) {
        for x in [a, b] {
            if x > lo && x < hi && (n == 0 || x > ends[n - 1]) {
                ends[n] = x;
                n += 1;
            }
        }
    }
    ends[n] = hi;
    n += 1;

    let mut x0 = lo;
    let mut f0 = p(lo).0;
    if f0 == 0.0 {
        // A root at `lo` itself is excluded; what matters is the sign just to its right,
        // that of the first non-vanishing derivative (the fourth is always positive).
        let (d1, d2, d3) = dp(lo);
        f0 = [d1, d2, d3].into_iter().find(|&v| v != 0.0).unwrap_or(1.0);
    }
    for &x1 in &ends[..n] {
        let f1 = p(x1).0;
        if crosses(f0, f1) {
            return Some(bracketed_halley(p, x0, f0, x1, f1, tol));
        }
        // Same sign at both ends (and f1 != 0): two roots hide around the extremum only if it
        // is a minimum of a positive stretch or a maximum of a negative one.
        let (d0, d1) = (dp(x0).0, dp(x1).0);
        let towards_zero = if f0 > 0.0 {
            d0 < 0.0 && d1 > 0.0
        } else {
            d0 > 0.0 && d1 < 0.0
        };
        if towards_zero {
            let xc = bracketed_halley(dp, x0, d0, x1, d1, tol_extremum);
            let fc = p(xc).0;
            if crosses(f0, fc) {
                return Some(bracketed_halley(p, x0, f0, xc, fc, tol));
            }
        }
        x0 = x1;
        f0 = f1;
    }
    None
}

/// Whether a function that is `fa != 0` at one end of a monotone stretch has a root in the
/// half-open stretch ending where it is `fb`.
#[inline]
fn crosses(fa: f64, fb: f64) -> bool {
    fb == 0.0 || (fa < 0.0) != (fb < 0.0)
}

/// The root of `f` in `[a, b]`, where `f` is monotone and `fa`, `fb` have opposite signs
/// (only the sign of `fa` is trusted); `f` returns the value and first two derivatives.
/// Halley steps (cubic convergence, and derivatives of a polynomial are cheap) that leave
/// the bracket or stop shrinking fast fall back to bisection, as in Numerical Recipes'
/// `rtsafe`, so a flat stretch near a double root still terminates.
fn bracketed_halley(f: impl Fn(f64) -> (f64, f64, f64), a: f64, fa: f64, b: f64, fb: f64, tol: f64) -> f64 {
    if fb == 0.0 {
        return b;
    }
    let (mut neg, mut pos) = if fa < 0.0 { (a, b) } else { (b, a) };
    // False position is a better start than the midpoint when the stretch is nearly linear.
    let mut x = a - fa * (b - a) / (fb - fa);
    if !(x > a.min(b) && x < a.max(b)) {
        x = 0.5 * (a + b);
    }
    let mut step_before_last = (b - a).abs();
    let mut last_step = step_before_last;
    for _ in 0..128 {
        let (fx, dfx, ddfx) = f(x);
        if fx == 0.0 {
            return x;
        }
        if fx < 0.0 {
            neg = x;
        } else {
            pos = x;
        }
        // Halley's step is Newton's divided by `den / f'²`. Near an extremum (f' -> 0) it
        // shrinks to nothing instead of blowing up, so it is only trusted as a modest
        // correction, and convergence is judged on Newton's step. One division per
        // iteration: its latency is what bounds the loop.
        let (d2, den) = (dfx * dfx, dfx * dfx - 0.5 * fx * ddfx);
        let step = if den > 0.5 * d2 && den < 2.0 * d2 {
            fx * dfx / den
        } else {
            fx / dfx
        };
        // Tested before the bracket: a converged step can round onto the bracket's end, and
        // bisecting then would throw the converged iterate away.
        if fx.abs() <= tol * dfx.abs() {
            return (x - step).clamp(a.min(b), a.max(b));
        }
        let (lo, hi) = if neg < pos { (neg, pos) } else { (pos, neg) };
        let next = x - step;
        let step = if next > lo && next < hi && step.abs() <= 0.5 * step_before_last {
            x = next;
            step.abs()
        } else {
            x = 0.5 * (lo + hi);
            if hi - lo <= 2.0 * tol {
                return x;
            }
            0.5 * (hi - lo)
        };
        step_before_last = last_step;
        last_step = step;
    }
    x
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

    #[test]
    fn quadratic_f64_roots() {
        let (a, b) = solve_quadratic_f64(1.0, -3.0, 2.0).unwrap();
        assert!((a - 1.0).abs() < 1e-15 && (b - 2.0).abs() < 1e-15);
        assert!(solve_quadratic_f64(1.0, 0.0, 1.0).is_none());
        let (a, b) = solve_quadratic_f64(1.0, -(1e8 + 1e-8), 1.0).unwrap();
        assert!((a - 1e-8).abs() / 1e-8 < 1e-14 && (b - 1e8).abs() / 1e8 < 1e-15);
        assert_eq!(solve_quadratic_f64(0.0, 2.0, -1.0), Some((0.5, 0.5)));
        assert_eq!(solve_quadratic_f64(2.0, 0.0, 0.0), Some((0.0, 0.0)));
    }

    /// Monic quartic coefficients `[c3, c2, c1, c0]` with the given roots.
    fn quartic_with_roots(r: [f64; 4]) -> [f64; 4] {
        let mut c = [1.0, 0.0, 0.0, 0.0, 0.0];
        for (k, &root) in r.iter().enumerate() {
            for i in (1..=k + 1).rev() {
                c[i] -= root * c[i - 1];
            }
        }
        [c[1], c[2], c[3], c[4]]
    }

    fn first_root(c: [f64; 4], lo: f64, hi: f64) -> Option<f64> {
        first_quartic_root_in(c[0], c[1], c[2], c[3], lo, hi)
    }

    #[test]
    fn quartic_first_root_in_interval() {
        let c = quartic_with_roots([1.0, 2.0, 3.0, 4.0]);
        assert!((first_root(c, 0.0, 10.0).unwrap() - 1.0).abs() < 1e-12);
        assert!((first_root(c, 1.5, 10.0).unwrap() - 2.0).abs() < 1e-12);
        assert!((first_root(c, 3.5, 10.0).unwrap() - 4.0).abs() < 1e-12);
        assert!(first_root(c, 4.5, 10.0).is_none());
        assert!(first_root(c, 2.2, 2.8).is_none());
        // a root exactly at `lo` is excluded, one exactly at `hi` included
        assert!((first_root(c, 1.0, 10.0).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(first_root(c, 1.5, 2.0), Some(2.0));
        // empty interval
        assert!(first_root(c, 3.0, 3.0).is_none());
        // no real roots: (x^2 + 1)(x^2 + 4)
        assert!(first_root([0.0, 5.0, 0.0, 4.0], -10.0, 10.0).is_none());
        // a double root (a ray tangent to the surface) is still found
        let c = quartic_with_roots([1.0, 1.0, -3.0, 5.0]);
        assert!((first_root(c, 0.0, 10.0).unwrap() - 1.0).abs() < 1e-6);
        // a tight pair, both separated, to the 1e-9 relative stopping step
        let c = quartic_with_roots([-2.0, 1.0, 1.0 + 1e-6, 5.0]);
        assert!((first_root(c, 0.0, 10.0).unwrap() - 1.0).abs() < 1e-9);
        assert!((first_root(c, 1.0 + 5e-7, 10.0).unwrap() - (1.0 + 1e-6)).abs() < 1e-9);
        // two complex roots whose real part hides a near miss: (x^2 + 1e-10)(x - 3)(x - 4)
        let c = quartic_with_roots([3.0, 4.0, 0.0, 0.0]);
        let eps = 1e-10;
        let c = [c[0], c[1] + eps, c[2] - 7.0 * eps, c[3] + 12.0 * eps];
        let got = first_root(c, -1.0, 10.0).unwrap();
        assert!((got - 3.0).abs() < 1e-8, "{got}");
    }

    #[test]
    fn quartic_first_root_matches_known_roots() {
        // Deterministic pseudo-random roots, including clustered ones, against the known answer.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for i in 0..20_000 {
            let mut r = [0.0; 4];
            for v in r.iter_mut() {
                *v = 6.0 * next() - 3.0;
            }
            if i % 3 == 0 {
                r[1] = r[0] + 1e-3 * (next() - 0.5);
            }
            let (lo, hi) = (4.0 * next() - 3.0, 1.0 + 2.0 * next());
            let c = quartic_with_roots(r);
            let expect = r.iter().copied().filter(|&x| x > lo && x <= hi).reduce(f64::min);
            let got = first_root(c, lo, hi);
            match (got, expect) {
                (Some(g), Some(e)) => {
                    // Rounding in p near a root moves it by about ε·Σ|c_i x^i| / |p'(root)|;
                    // clustered roots are that ill-conditioned whatever the method.
                    let slope: f64 = r.iter().filter(|&&x| x != e).map(|&x| e - x).product();
                    let size: f64 = [1.0, c[0], c[1], c[2], c[3]].iter().map(|c| c.abs()).sum();
                    let tol = 1e-8 + 1e-14 * size * e.abs().max(1.0).powi(4) / slope.abs();
                    assert!((g - e).abs() < tol, "{r:?} in ({lo}, {hi}]: {g} vs {e}");
                }
                (None, None) => {}
                // roots within rounding of an end may land on either side
                (g, e) => {
                    let near_end = r.iter().any(|&x| (x - lo).abs() < 1e-9 || (x - hi).abs() < 1e-9);
                    assert!(near_end, "{r:?} in ({lo}, {hi}]: {g:?} vs {e:?}");
                }
            }
        }
    }
}
