//! The LUT and matrix files an OCIO `FileTransform` names, read as OCIO reads them:
//! Sony Imageworks `.spi1d` and `.spimtx`, and Iridas/Resolve `.cube` (1D or 3D), with the
//! lookups OCIO's CPU path does (linear 1D, exact inverse of a monotonic 1D table,
//! tetrahedral or trilinear 3D).

use glam::Vec3;
use std::path::Path;

/// A 1D table over `[from, to]`, one curve per channel (one shared curve is stored three
/// times, so lookups need not branch).
#[derive(Debug, Clone, PartialEq)]
pub struct Lut1d {
    pub from: f32,
    pub to: f32,
    pub curves: [Vec<f32>; 3],
}

/// A 3D table of `n³` entries, red fastest (the `.cube` order), over `[0, 1]³`.
#[derive(Debug, Clone, PartialEq)]
pub struct Lut3d {
    pub n: usize,
    pub data: Vec<Vec3>,
}

/// What a LUT file holds.
#[derive(Debug, Clone, PartialEq)]
pub enum LutFile {
    OneD(Lut1d),
    ThreeD(Lut3d),
    /// `rgb' = m·rgb + offset`, the `.spimtx` matrix.
    Matrix {
        m: [[f64; 3]; 3],
        offset: [f64; 3],
    },
}

/// A malformed file: the line (1-based; 0 when the file as a whole is wrong) and the problem.
pub type LutError = (usize, String);

/// Reads a LUT file by its extension.
pub fn read(path: &Path) -> Result<LutFile, LutError> {
    let text = std::fs::read_to_string(path).map_err(|e| (0, format!("cannot read it: {e}")))?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "spi1d" => parse_spi1d(&text).map(LutFile::OneD),
        "spimtx" => parse_spimtx(&text),
        "cube" => parse_cube(&text),
        other => Err((
            0,
            format!("LUT files of type .{other} are not supported (.spi1d, .spimtx and .cube are)"),
        )),
    }
}

fn number(tok: &str, line: usize) -> Result<f32, LutError> {
    tok.parse::<f32>()
        .map_err(|_| (line, format!("expected a number, found {tok:?}")))
}

/// `.spi1d`: `Version 1`, `From a b`, `Length n`, `Components 1|3`, then `{` n rows `}`.
pub fn parse_spi1d(text: &str) -> Result<Lut1d, LutError> {
    let (mut from, mut to, mut len, mut comps) = (0.0f32, 1.0f32, None, 1usize);
    let mut rows: Vec<[f32; 3]> = Vec::new();
    let mut in_data = false;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let l = raw.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        if !in_data {
            let mut t = l.split_whitespace();
            match t.next().unwrap_or("") {
                "Version" => {}
                "From" => {
                    from = number(t.next().unwrap_or(""), line)?;
                    to = number(t.next().unwrap_or(""), line)?;
                }
                "Length" => {
                    let n = t.next().unwrap_or("");
                    len = Some(
                        n.parse::<usize>()
                            .map_err(|_| (line, format!("expected a length, found {n:?}")))?,
                    );
                }
                "Components" => {
                    let c = t.next().unwrap_or("");
                    comps = c
                        .parse()
                        .map_err(|_| (line, format!("expected 1 or 3 components, found {c:?}")))?;
                }
                "{" => in_data = true,
                other => return Err((line, format!("unknown .spi1d header {other:?}"))),
            }
            continue;
        }
        if l == "}" {
            break;
        }
        let vals = l
            .split_whitespace()
            .map(|t| number(t, line))
            .collect::<Result<Vec<f32>, _>>()?;
        match (comps, vals.len()) {
            (1, 1) => rows.push([vals[0]; 3]),
            (3, 3) => rows.push([vals[0], vals[1], vals[2]]),
            (c, n) => return Err((line, format!("expected {c} values, found {n}"))),
        }
    }
    let len = len.ok_or((0, "no Length line".to_string()))?;
    if rows.len() != len || len < 2 {
        return Err((0, format!("Length says {len} entries, the table has {}", rows.len())));
    }
    let curve = |c: usize| rows.iter().map(|r| r[c]).collect::<Vec<f32>>();
    Ok(Lut1d {
        from,
        to,
        curves: [curve(0), curve(1), curve(2)],
    })
}

/// `.spimtx`: twelve numbers, three rows of `m0 m1 m2 offset`; offsets are in 16-bit code
/// values (divided by 65535), as OCIO reads them.
pub fn parse_spimtx(text: &str) -> Result<LutFile, LutError> {
    let vals = text
        .split_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| (0, format!("expected a number, found {t:?}")))
        })
        .collect::<Result<Vec<f64>, _>>()?;
    if vals.len() != 12 {
        return Err((0, format!("a .spimtx holds 12 numbers, this one {}", vals.len())));
    }
    let row = |r: usize| [vals[4 * r], vals[4 * r + 1], vals[4 * r + 2]];
    Ok(LutFile::Matrix {
        m: [row(0), row(1), row(2)],
        offset: [vals[3] / 65535.0, vals[7] / 65535.0, vals[11] / 65535.0],
    })
}

/// `.cube`: `LUT_1D_SIZE n` or `LUT_3D_SIZE n`, optional `DOMAIN_MIN`/`DOMAIN_MAX` (only the
/// unit domain is supported for 3D tables), `TITLE`, then rows of `r g b`, red fastest.
pub fn parse_cube(text: &str) -> Result<LutFile, LutError> {
    let (mut size1, mut size3) = (None, None);
    let (mut dmin, mut dmax) = (0.0f32, 1.0f32);
    let mut rows: Vec<Vec3> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let l = raw.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let mut t = l.split_whitespace();
        let first = t.next().unwrap_or("");
        let size = |t: &mut std::str::SplitWhitespace| {
            let n = t.next().unwrap_or("");
            n.parse::<usize>()
                .map_err(|_| (line, format!("expected a size, found {n:?}")))
        };
        match first {
            "TITLE" => {}
            "LUT_1D_SIZE" => size1 = Some(size(&mut t)?),
            "LUT_3D_SIZE" => size3 = Some(size(&mut t)?),
            "DOMAIN_MIN" | "DOMAIN_MAX" => {
                let v = [t.next(), t.next(), t.next()].map(|x| number(x.unwrap_or(""), line));
                let v0 = v[0].clone()?;
                if v.iter().any(|x| x.as_ref().ok() != Some(&v0)) {
                    return Err((line, "a domain that differs by channel is not supported".into()));
                }
                if first == "DOMAIN_MIN" {
                    dmin = v0;
                } else {
                    dmax = v0;
                }
            }
            _ => {
                let r = number(first, line)?;
                let g = number(t.next().unwrap_or(""), line)?;
                let b = number(t.next().unwrap_or(""), line)?;
                rows.push(Vec3::new(r, g, b));
            }
        }
    }
    match (size1, size3) {
        (Some(n), None) if rows.len() == n && n >= 2 => {
            let curve = |c: usize| rows.iter().map(|r| r[c]).collect::<Vec<f32>>();
            Ok(LutFile::OneD(Lut1d {
                from: dmin,
                to: dmax,
                curves: [curve(0), curve(1), curve(2)],
            }))
        }
        (None, Some(n)) if rows.len() == n * n * n && n >= 2 => {
            if dmin != 0.0 || dmax != 1.0 {
                return Err((
                    0,
                    format!("a 3D domain of [{dmin}, {dmax}] is not supported (only [0, 1])"),
                ));
            }
            Ok(LutFile::ThreeD(Lut3d { n, data: rows }))
        }
        (None, None) => Err((0, "no LUT_1D_SIZE or LUT_3D_SIZE line".into())),
        _ => Err((0, format!("the size line does not match the {} rows", rows.len()))),
    }
}

impl Lut1d {
    /// Linear interpolation; inputs outside `[from, to]` take the end values.
    #[inline]
    pub fn apply(&self, x: Vec3) -> Vec3 {
        let scale = (self.curves[0].len() - 1) as f32 / (self.to - self.from);
        let f = |c: usize, v: f32| {
            let curve = &self.curves[c];
            let last = curve.len() - 1;
            // max/min rather than clamp: a NaN lands on the first entry.
            let p = ((v - self.from) * scale).max(0.0).min(last as f32);
            let i = (p as usize).min(last - 1);
            let t = p - i as f32;
            curve[i] + t * (curve[i + 1] - curve[i])
        };
        Vec3::new(f(0, x.x), f(1, x.y), f(2, x.z))
    }

    /// The exact inverse of [`Lut1d::apply`] for a non-decreasing (or non-increasing)
    /// curve: the input whose lookup is `y`, values beyond the curve's range taking the
    /// domain's ends. On a flat run the run's first input is returned.
    #[inline]
    pub fn apply_inverse(&self, y: Vec3) -> Vec3 {
        let step = (self.to - self.from) / (self.curves[0].len() - 1) as f32;
        let f = |c: usize, v: f32| {
            let curve = &self.curves[c];
            let rising = curve[curve.len() - 1] >= curve[0];
            let key = |e: f32| if rising { e } else { -e };
            let v = key(v);
            // First index whose value is >= v.
            let k = curve.partition_point(|&e| key(e) < v);
            if k == 0 {
                return self.from;
            }
            if k >= curve.len() {
                return self.to;
            }
            let (a, b) = (key(curve[k - 1]), key(curve[k]));
            let t = if b > a { (v - a) / (b - a) } else { 0.0 };
            self.from + step * ((k - 1) as f32 + t)
        };
        Vec3::new(f(0, y.x), f(1, y.y), f(2, y.z))
    }
}

impl Lut3d {
    fn at(&self, r: usize, g: usize, b: usize) -> Vec3 {
        self.data[(b * self.n + g) * self.n + r]
    }

    /// The lower corner of the cell that holds `t` ∈ [0, 1]³ (clamped; NaN to 0) and the
    /// fractions within it.
    fn cell(&self, t: Vec3) -> ((usize, usize, usize), Vec3) {
        let p = t.max(Vec3::ZERO).min(Vec3::ONE) * (self.n - 1) as f32;
        let i = p.as_uvec3().min(glam::UVec3::splat(self.n as u32 - 2));
        ((i.x as usize, i.y as usize, i.z as usize), p - i.as_vec3())
    }

    /// Tetrahedral interpolation at `t` ∈ [0, 1]³ (clamped), as OCIO's CPU renderer.
    pub fn tetrahedral(&self, t: Vec3) -> Vec3 {
        let ((r, g, b), f) = self.cell(t);
        let c000 = self.at(r, g, b);
        let c111 = self.at(r + 1, g + 1, b + 1);
        let (fr, fg, fb) = (f.x, f.y, f.z);
        if fr > fg {
            if fg > fb {
                let c100 = self.at(r + 1, g, b);
                let c110 = self.at(r + 1, g + 1, b);
                c000 + (c100 - c000) * fr + (c110 - c100) * fg + (c111 - c110) * fb
            } else if fr > fb {
                let c100 = self.at(r + 1, g, b);
                let c101 = self.at(r + 1, g, b + 1);
                c000 + (c100 - c000) * fr + (c101 - c100) * fb + (c111 - c101) * fg
            } else {
                let c001 = self.at(r, g, b + 1);
                let c101 = self.at(r + 1, g, b + 1);
                c000 + (c001 - c000) * fb + (c101 - c001) * fr + (c111 - c101) * fg
            }
        } else if fb > fg {
            let c001 = self.at(r, g, b + 1);
            let c011 = self.at(r, g + 1, b + 1);
            c000 + (c001 - c000) * fb + (c011 - c001) * fg + (c111 - c011) * fr
        } else if fb > fr {
            let c010 = self.at(r, g + 1, b);
            let c011 = self.at(r, g + 1, b + 1);
            c000 + (c010 - c000) * fg + (c011 - c010) * fb + (c111 - c011) * fr
        } else {
            let c010 = self.at(r, g + 1, b);
            let c110 = self.at(r + 1, g + 1, b);
            c000 + (c010 - c000) * fg + (c110 - c010) * fr + (c111 - c110) * fb
        }
    }

    /// Trilinear interpolation at `t` ∈ [0, 1]³ (clamped).
    pub fn trilinear(&self, t: Vec3) -> Vec3 {
        let ((r, g, b), f) = self.cell(t);
        let lerp = |a: Vec3, b: Vec3, t: f32| a + (b - a) * t;
        let x00 = lerp(self.at(r, g, b), self.at(r + 1, g, b), f.x);
        let x10 = lerp(self.at(r, g + 1, b), self.at(r + 1, g + 1, b), f.x);
        let x01 = lerp(self.at(r, g, b + 1), self.at(r + 1, g, b + 1), f.x);
        let x11 = lerp(self.at(r, g + 1, b + 1), self.at(r + 1, g + 1, b + 1), f.x);
        lerp(lerp(x00, x10, f.y), lerp(x01, x11, f.y), f.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spi1d_lookup_and_inverse() {
        let lut = parse_spi1d("Version 1\nFrom 0.0 2.0\nLength 3\nComponents 1\n{\n 0\n 0.5\n 4\n}\n").unwrap();
        assert_eq!(lut.apply(Vec3::splat(0.5)), Vec3::splat(0.25));
        assert_eq!(lut.apply(Vec3::splat(1.5)), Vec3::splat(2.25));
        assert_eq!(lut.apply(Vec3::splat(-3.0)), Vec3::ZERO);
        assert_eq!(lut.apply(Vec3::splat(9.0)), Vec3::splat(4.0));
        for x in [0.0f32, 0.3, 1.0, 1.7, 2.0] {
            let y = lut.apply(Vec3::splat(x));
            assert!((lut.apply_inverse(y).x - x).abs() < 1e-6, "{x}");
        }
    }

    #[test]
    fn spi1d_errors_name_the_line() {
        let e = parse_spi1d("Version 1\nFrom 0 1\nLength 2\n{\n 0\n x\n}\n").unwrap_err();
        assert_eq!(e.0, 6);
    }

    #[test]
    fn cube_identity_interpolates_exactly() {
        let mut text = String::from("LUT_3D_SIZE 3\n");
        for b in 0..3 {
            for g in 0..3 {
                for r in 0..3 {
                    text += &format!("{} {} {}\n", r as f32 / 2.0, g as f32 / 2.0, b as f32 / 2.0);
                }
            }
        }
        let LutFile::ThreeD(lut) = parse_cube(&text).unwrap() else {
            panic!("a 3D table")
        };
        for t in [
            Vec3::new(0.1, 0.7, 0.4),
            Vec3::new(0.9, 0.2, 0.6),
            Vec3::ONE,
            Vec3::ZERO,
        ] {
            assert!((lut.tetrahedral(t) - t).abs().max_element() < 1e-6);
            assert!((lut.trilinear(t) - t).abs().max_element() < 1e-6);
        }
    }

    #[test]
    fn spimtx_offsets_are_16_bit_codes() {
        let LutFile::Matrix { m, offset } = parse_spimtx("1 0 0 65535\n0 2 0 0\n0 0 3 0\n").unwrap() else {
            panic!("a matrix")
        };
        assert_eq!(m[1][1], 2.0);
        assert_eq!(offset[0], 1.0);
    }
}
