//! Piecewise-constant distributions over [0, 1) and [0, 1)²: a tabulated function sampled
//! in proportion to its values, as Cycles samples its world's importance map (a marginal
//! distribution over rows, one conditional distribution per row, each inverted linearly
//! within the chosen cell so that the samples stay stratified).

/// A distribution over [0, 1) proportional to a step function of `n` equal cells.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution1D {
    /// The cells' values (non-negative).
    func: Vec<f32>,
    /// The running integral at each cell's start, normalised, and 1 at the end (n + 1).
    cdf: Vec<f32>,
    /// ∫ f over [0, 1).
    integral: f32,
}

impl Distribution1D {
    /// The distribution of `func`'s cells. Negative and non-finite values count as 0; an
    /// all-zero function samples uniformly (its [`Distribution1D::integral`] is 0).
    pub fn new(func: &[f32]) -> Self {
        let func: Vec<f32> = func
            .iter()
            .map(|&f| if f.is_finite() { f.max(0.0) } else { 0.0 })
            .collect();
        let n = func.len().max(1);
        // Summed in f64: a long row of tiny values next to a bright one must keep its cells.
        let mut cdf = Vec::with_capacity(n + 1);
        let mut acc = 0.0f64;
        cdf.push(0.0f64);
        for &f in &func {
            acc += f as f64 / n as f64;
            cdf.push(acc);
        }
        let integral = acc;
        let cdf = if integral > 0.0 {
            cdf.iter().map(|&c| (c / integral) as f32).collect()
        } else {
            (0..=n).map(|i| i as f32 / n as f32).collect()
        };
        Distribution1D {
            func,
            cdf,
            integral: integral as f32,
        }
    }

    pub fn len(&self) -> usize {
        self.func.len()
    }

    pub fn is_empty(&self) -> bool {
        self.func.is_empty()
    }

    pub fn integral(&self) -> f32 {
        self.integral
    }

    /// The point `u` maps to, its density, and its cell. `u` in [0, 1).
    #[inline]
    pub fn sample(&self, u: f32) -> (f32, f32, usize) {
        let n = self.func.len();
        // The last cell whose cdf is at most u (cells of zero width are never chosen).
        let cell = self.cdf[1..n].partition_point(|&c| c <= u);
        let (c0, c1) = (self.cdf[cell], self.cdf[cell + 1]);
        let du = if c1 > c0 {
            ((u - c0) / (c1 - c0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let x = ((cell as f32 + du) / n as f32).min(1.0 - f32::EPSILON / 2.0);
        (x, self.pdf_of_cell(cell), cell)
    }

    /// The density at `x` in [0, 1).
    #[inline]
    pub fn pdf(&self, x: f32) -> f32 {
        let n = self.func.len();
        self.pdf_of_cell(((x * n as f32) as usize).min(n - 1))
    }

    #[inline]
    fn pdf_of_cell(&self, cell: usize) -> f32 {
        if self.integral > 0.0 {
            self.func[cell] / self.integral
        } else {
            1.0
        }
    }
}

/// A distribution over [0, 1)² proportional to a grid of `width` × `height` values, rows
/// from v = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution2D {
    rows: Vec<Distribution1D>,
    marginal: Distribution1D,
}

impl Distribution2D {
    /// `values` row by row (`width` × `height` of them).
    pub fn new(values: &[f32], width: usize, height: usize) -> Self {
        assert_eq!(values.len(), width * height, "a grid of {width} × {height}");
        let rows: Vec<Distribution1D> = values.chunks_exact(width).map(Distribution1D::new).collect();
        let marginal = Distribution1D::new(&rows.iter().map(Distribution1D::integral).collect::<Vec<_>>());
        Distribution2D { rows, marginal }
    }

    /// ∫∫ f over the square.
    pub fn integral(&self) -> f32 {
        self.marginal.integral()
    }

    /// The point `u` maps to and its density.
    #[inline]
    pub fn sample(&self, u: crate::math::Vec2) -> (crate::math::Vec2, f32) {
        let (v, pdf_v, row) = self.marginal.sample(u.y);
        let (x, pdf_u, _) = self.rows[row].sample(u.x);
        (crate::math::Vec2::new(x, v), pdf_v * pdf_u)
    }

    /// The density at `p`.
    #[inline]
    pub fn pdf(&self, p: crate::math::Vec2) -> f32 {
        let h = self.rows.len();
        let row = ((p.y * h as f32) as usize).min(h - 1);
        self.marginal.pdf(p.y) * self.rows[row].pdf(p.x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec2;

    #[test]
    fn one_dimension_follows_the_steps() {
        let d = Distribution1D::new(&[1.0, 3.0, 0.0, 4.0]);
        assert!((d.integral() - 2.0).abs() < 1e-6);
        // The cdf is 0, 1/8, 1/2, 1/2, 1: u = 0.3 is 7/15 of the way through cell 1.
        let (x, pdf, cell) = d.sample(0.3);
        assert_eq!(cell, 1);
        assert!((x - (1.0 + 0.175 / 0.375) / 4.0).abs() < 1e-6, "{x}");
        assert!((pdf - 1.5).abs() < 1e-6);
        // The empty cell is skipped, and its density is 0.
        assert_eq!(d.sample(0.5).2, 3);
        assert_eq!(d.pdf(0.6), 0.0);
        assert!((d.pdf(0.9) - 2.0).abs() < 1e-6);
    }

    #[test]
    fn zero_functions_sample_uniformly() {
        let d = Distribution1D::new(&[0.0, f32::NAN, -1.0]);
        assert_eq!(d.integral(), 0.0);
        let (x, pdf, _) = d.sample(0.5);
        assert!((x - 0.5).abs() < 1e-6 && pdf == 1.0);
    }

    #[test]
    fn samples_land_where_the_density_says() {
        // A histogram of stratified samples matches each cell's share.
        let values = [0.5, 2.0, 0.0, 1.0, 4.0, 0.5];
        let d = Distribution2D::new(&values, 3, 2);
        let total: f32 = values.iter().sum();
        let mut counts = [0usize; 6];
        let n = 400;
        for i in 0..n {
            for j in 0..n {
                let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let (p, pdf) = d.sample(u);
                assert!((pdf - d.pdf(p)).abs() < 1e-4 * pdf.max(1.0), "{p} {pdf}");
                counts[(p.y * 2.0) as usize * 3 + (p.x * 3.0) as usize] += 1;
            }
        }
        for (k, &c) in counts.iter().enumerate() {
            let share = c as f32 / (n * n) as f32;
            assert!((share - values[k] / total).abs() < 2e-3, "cell {k}: {share}");
        }
        // The density integrates to 1: the mean of f/pdf over samples is the integral.
        assert!((d.integral() - total / 6.0).abs() < 1e-6);
    }
}
