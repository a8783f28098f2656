//! OCIO's grading transforms as Blender's looks use them: `GradingPrimaryTransform` in its
//! log style (the AgX contrast looks) and the shadows zone of `GradingToneTransform` (AgX
//! Punchy), with OCIO's defaults and its order of operations (OCIO's `GradingPrimary.cpp`,
//! `GradingTone.cpp` and their CPU renderers define them).

use super::yaml::{Node, Value};
use glam::Vec3;

type ParseError = (usize, String);

/// Rec.709 luma, which OCIO's grading saturation uses whatever the config's `luma` says.
const LUMA: Vec3 = Vec3::new(0.2126, 0.7152, 0.0722);

fn num(n: Option<&Node>) -> Option<f64> {
    n.and_then(Node::as_str).and_then(|s| s.parse().ok())
}

/// An `{rgb: [r, g, b], master: m}` value as (rgb, master).
fn rgbm(n: Option<&Node>, default: f64) -> Result<(Vec3, f32), ParseError> {
    let Some(n) = n else {
        return Ok((Vec3::splat(default as f32), default as f32));
    };
    let rgb: Vec<f64> = n
        .get("rgb")
        .map(|r| r.as_seq().iter().filter_map(|v| v.as_str()?.parse().ok()).collect())
        .unwrap_or_default();
    match (rgb.as_slice(), num(n.get("master"))) {
        ([r, g, b], Some(m)) => Ok((Vec3::new(*r as f32, *g as f32, *b as f32), m as f32)),
        _ => Err((n.line, "expected {rgb: [r, g, b], master: m}".into())),
    }
}

/// Both grading transforms default to the log style, the only one implemented here.
fn log_style(n: &Node, what: &str) -> Result<(), ParseError> {
    match n.get("style").and_then(Node::as_str).unwrap_or("log") {
        "log" => Ok(()),
        style => Err((n.line, format!("{what} style {style:?} is not supported (only log)"))),
    }
}

/// `GradingPrimaryTransform`, style log, forward: brightness, contrast about a pivot, gamma
/// between the black and white pivots, saturation, clamp.
#[derive(Debug, Clone, PartialEq)]
pub struct PrimaryLog {
    brightness: Vec3,
    contrast: Vec3,
    /// The exponent of the gamma step (1 / the gamma the config gives).
    gamma_exponent: Vec3,
    pivot: f32,
    pivot_black: f32,
    pivot_white: f32,
    saturation: f32,
    clamp_black: f32,
    clamp_white: f32,
}

impl PrimaryLog {
    pub fn parse(n: &Node) -> Result<Self, ParseError> {
        log_style(n, "GradingPrimaryTransform")?;
        if let Some(dir) = n.get("direction").and_then(Node::as_str) {
            if dir != "forward" && dir != "inverse" {
                return Err((n.line, format!("unknown direction {dir:?}")));
            }
        }
        let (b, bm) = rgbm(n.get("brightness"), 0.0)?;
        let (c, cm) = rgbm(n.get("contrast"), 1.0)?;
        let (g, gm) = rgbm(n.get("gamma"), 1.0)?;
        let pivot = n.get("pivot");
        let clamp = n.get("clamp");
        let get = |m: Option<&Node>, k: &str, d: f64| num(m.and_then(|m| m.get(k))).unwrap_or(d);
        // OCIO computes these in f64, then stores f32.
        let brightness = ((b.as_dvec3() + f64::from(bm)) * (6.25 / 1023.0)).as_vec3();
        Ok(PrimaryLog {
            brightness,
            contrast: c * cm,
            gamma_exponent: Vec3::ONE / (g * gm),
            pivot: (0.5 + 0.5 * get(pivot, "contrast", -0.2)) as f32,
            pivot_black: get(pivot, "black", 0.0) as f32,
            pivot_white: get(pivot, "white", 1.0) as f32,
            saturation: num(n.get("saturation")).unwrap_or(1.0) as f32,
            clamp_black: get(clamp, "black", f64::NEG_INFINITY) as f32,
            clamp_white: get(clamp, "white", f64::INFINITY) as f32,
        })
    }

    pub fn apply(&self, x: Vec3) -> Vec3 {
        let p = Vec3::splat(self.pivot);
        let mut v = (x + self.brightness - p) * self.contrast + p;
        if self.gamma_exponent != Vec3::ONE {
            let range = self.pivot_white - self.pivot_black;
            let d = v - Vec3::splat(self.pivot_black);
            let e = self.gamma_exponent;
            let f = |d: f32, e: f32| (d.abs() / range).powf(e).copysign(d) * range + self.pivot_black;
            v = Vec3::new(f(d.x, e.x), f(d.y, e.y), f(d.z, e.z));
        }
        if self.saturation != 1.0 {
            let l = Vec3::splat(v.dot(LUMA));
            v = l + (v - l) * self.saturation;
        }
        v.max(Vec3::splat(self.clamp_black)).min(Vec3::splat(self.clamp_white))
    }
}

/// The shadows zone of `GradingToneTransform` (log style): a smooth curve through
/// `(pivot, pivot)` and `(start, start)` whose slope at the pivot is the zone's value, linear
/// below the pivot and the identity above `start`. Values below 1 darken, above 1 lighten.
#[derive(Debug, Clone, PartialEq)]
pub struct Tone {
    /// One pass per channel (that channel's value), then the master pass on all three.
    rgb: [Shadow; 3],
    master: Shadow,
}

#[derive(Debug, Clone, PartialEq)]
struct Shadow {
    value: f32,
    x0: f32,
    x1: f32,
    x2: f32,
    y1: f32,
    m0: f32,
}

impl Shadow {
    fn new(value: f32, start: f32, pivot: f32) -> Shadow {
        let x0 = pivot;
        let x2 = start.max(pivot + 0.01);
        let x1 = x0 + (x2 - x0) * 0.5;
        let (y0, y2) = (x0, x2);
        let m0 = if value < 1.0 {
            value.max(0.01)
        } else {
            (2.0 - value).max(0.01)
        };
        let m2 = 1.0;
        let y1 =
            (0.5 / (x2 - x0)) * ((2.0 * y0 + m0 * (x1 - x0)) * (x2 - x1) + (2.0 * y2 - m2 * (x2 - x1)) * (x1 - x0));
        Shadow {
            value,
            x0,
            x1,
            x2,
            y1,
            m0,
        }
    }

    fn apply(&self, t: f32) -> f32 {
        let Shadow {
            value,
            x0,
            x1,
            x2,
            y1,
            m0,
        } = *self;
        let (y0, y2, m2) = (x0, x2, 1.0f32);
        if value == 1.0 {
            return t;
        }
        if value < 1.0 {
            if t < x0 {
                return (t - x0) * m0 + y0;
            }
            if t >= x2 {
                return (t - x2) * m2 + y2;
            }
            if t < x1 {
                let tl = (t - x0) / (x1 - x0);
                y0 * (1.0 - tl * tl) + y1 * tl * tl + m0 * (1.0 - tl) * tl * (x1 - x0)
            } else {
                let tr = (t - x1) / (x2 - x1);
                y1 * (1.0 - tr) * (1.0 - tr) + y2 * (2.0 - tr) * tr + m2 * (tr - 1.0) * tr * (x2 - x1)
            }
        } else {
            // The inverse of the darkening curve with slope 2 − value.
            if t < y0 {
                return (t - y0) / m0 + x0;
            }
            if t >= y2 {
                return (t - y2) / m2 + x2;
            }
            if t < y1 {
                let (b, a, c) = (m0 * (x1 - x0), y1 - y0 - m0 * (x1 - x0), y0 - t);
                (-2.0 * c) / ((b * b - 4.0 * a * c).sqrt() + b) * (x1 - x0) + x0
            } else {
                let (b, a, c) = (2.0 * y2 - 2.0 * y1 - m2 * (x2 - x1), y1 - y2 + m2 * (x2 - x1), y1 - t);
                (-2.0 * c) / ((b * b - 4.0 * a * c).sqrt() + b) * (x2 - x1) + x1
            }
        }
    }
}

impl Tone {
    pub fn parse(n: &Node) -> Result<Self, ParseError> {
        log_style(n, "GradingToneTransform")?;
        if let Value::Map(entries) = &n.value {
            for (k, v) in entries {
                let identity = match k.as_str() {
                    "shadows" | "style" | "direction" | "name" => true,
                    "s_contrast" => num(Some(v)) == Some(1.0),
                    _ => rgbm(Some(v), 1.0)
                        .map(|(rgb, m)| rgb == Vec3::ONE && m == 1.0)
                        .unwrap_or(false),
                };
                if !identity {
                    return Err((
                        v.line,
                        format!("GradingToneTransform zone {k:?} is not supported (only shadows)"),
                    ));
                }
            }
        }
        let shadows = n.get("shadows");
        let (rgb, master) = rgbm(shadows, 1.0)?;
        let get = |k: &str, d: f64| num(shadows.and_then(|s| s.get(k))).unwrap_or(d) as f32;
        let (start, pivot) = (get("start", 0.5), get("pivot", 0.0));
        Ok(Tone {
            rgb: [
                Shadow::new(rgb.x, start, pivot),
                Shadow::new(rgb.y, start, pivot),
                Shadow::new(rgb.z, start, pivot),
            ],
            master: Shadow::new(master, start, pivot),
        })
    }

    pub fn apply(&self, x: Vec3) -> Vec3 {
        let v = Vec3::new(self.rgb[0].apply(x.x), self.rgb[1].apply(x.y), self.rgb[2].apply(x.z));
        let v = v.map(|c| self.master.apply(c));
        // OCIO ends every tone op that is not bypassed with the half-float maximum.
        v.min(Vec3::splat(65504.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The transform under the key `t` of a YAML snippet.
    fn transform(yaml: &str) -> Node {
        let doc = super::super::yaml::parse(yaml).unwrap();
        doc.get("t").unwrap().clone()
    }

    /// OCIO's values for AgX Punchy's shadows (rgb 0.2, then master 0.35, start 0.4,
    /// pivot 0.1): 0 → 0.093, 0.2 → 0.1327, 0.25 → 0.1888, 0.3 → 0.2728, 0.4 unchanged.
    #[test]
    fn punchy_shadows_match_ocio() {
        let t = transform(
            "t: !<GradingToneTransform>\n  shadows: {rgb: [0.2, 0.2, 0.2], master: 0.35, start: 0.4, pivot: 0.1}\n",
        );
        let tone = Tone::parse(&t).unwrap();
        for (x, want) in [
            (0.0, 0.093),
            (0.2, 0.1327),
            (0.25, 0.1888),
            (0.3, 0.2728),
            (0.4, 0.4),
            (0.7, 0.7),
        ] {
            let got = tone.apply(Vec3::splat(x)).x;
            assert!((got - want).abs() < 6e-4, "{x}: {got} vs {want}");
        }
    }

    #[test]
    fn primary_log_contrast_about_the_pivot() {
        let t = transform(
            "t: !<GradingPrimaryTransform>\n  style: log\n  contrast: {rgb: [1.4, 1.4, 1.4], master: 1}\n  saturation: 0.95\n  pivot: {contrast: -0.2}\n",
        );
        let g = PrimaryLog::parse(&t).unwrap();
        // Grey: saturation does nothing; 1.4·x − 0.16.
        assert!((g.apply(Vec3::splat(0.5)).x - 0.54).abs() < 1e-6);
        assert!((g.apply(Vec3::splat(0.4)).x - 0.4).abs() < 1e-6);
    }
}
