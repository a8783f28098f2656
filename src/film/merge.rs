//! Combines the parts of one render made apart (regions of the frame, ranges of the sample
//! sequence, on any number of machines) into the render they are parts of. Each pixel is
//! the mean of its parts weighted by their sample counts, `Σ nᵢ·meanᵢ / Σ nᵢ` in f64: a
//! region rendered once is copied bit for bit, and sample ranges combine as if taken in one
//! render. Parts are checked first: one scene and one set of settings (their stamps),
//! regions that tile the frame, ranges that do not overlap, the same samples everywhere.

use super::image_io::SampleCount;
use super::part::{Part, Stamp};
use crate::render::PixelRegion;
use std::path::PathBuf;

/// Why parts do not make one render. Each message names the files.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error("nothing to merge: give the parts")]
    NoParts,
    #[error(
        "{path}: not a part of a render (its header has no raytracer/scene and raytracer/samples: \
         parts are the EXRs `raytracer render -o PART.exr` writes)"
    )]
    NotAPart { path: PathBuf },
    #[error("{path}: {what} is {found}, but {first}'s is {expected}: the parts come from different renders")]
    Differs {
        path: PathBuf,
        first: PathBuf,
        what: &'static str,
        found: String,
        expected: String,
    },
    #[error(
        "{path} is denoised: denoised parts do not add up (denoising is not linear). Render the parts \
         with --no-denoise; merge denoises the whole as the scene asks"
    )]
    Denoised { path: PathBuf },
    #[error(
        "{path} is an interrupted render: it has fewer samples than planned. Finish it with \
         `raytracer render ... --resume {path}` (the same arguments), then merge"
    )]
    Interrupted { path: PathBuf },
    #[error("{a} and {b} overlap: {what}")]
    Overlap { a: PathBuf, b: PathBuf, what: String },
    #[error("the parts leave {missing} pixels of the {width}x{height} frame uncovered, the first at ({x}, {y})")]
    Uncovered {
        missing: u64,
        width: u32,
        height: u32,
        x: u32,
        y: u32,
    },
    #[error("{a} holds samples {a_samples} and {b} holds {b_samples}: every region needs the same samples")]
    UnequalSamples {
        a: PathBuf,
        a_samples: String,
        b: PathBuf,
        b_samples: String,
    },
}

/// Channels that hold a pixel's first sample alone (as Cycles writes them), taken from the
/// part that has the earliest samples rather than averaged.
fn first_sample_only(channel: &str) -> bool {
    (channel.ends_with("Depth.Z") && !channel.ends_with("Denoising Depth.Z")) || channel.ends_with("Object Index.X")
}

/// Channels that count samples, which add up.
fn sample_count(channel: &str) -> bool {
    channel.ends_with("Debug Sample Count.X")
}

/// The parts' samples as sorted, merged runs `[start, end)`.
fn runs(group: &[(&PathBuf, &Part)]) -> Vec<(u32, u32)> {
    let mut v: Vec<(u32, u32)> = group
        .iter()
        .map(|(_, p)| samples_of(p))
        .map(|s| (s.first, s.first + s.taken))
        .collect();
    v.sort_unstable();
    let mut out: Vec<(u32, u32)> = Vec::new();
    for (a, b) in v {
        match out.last_mut() {
            Some(last) if last.1 == a => last.1 = b,
            _ => out.push((a, b)),
        }
    }
    out
}

fn samples_of(p: &Part) -> SampleCount {
    p.stamp.samples.unwrap_or(SampleCount {
        taken: 0,
        first: 0,
        spp: 0,
    })
}

fn show_runs(runs: &[(u32, u32)]) -> String {
    runs.iter()
        .map(|(a, b)| format!("{a}..{b}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn show_region(r: &PixelRegion) -> String {
    format!("{},{},{},{}", r.x0, r.y0, r.x1, r.y1)
}

/// Checks that `parts` (with the files they were read from) make one render, and combines
/// them into it: a part covering the whole frame, whose stamp counts the samples of all.
pub fn merge(parts: &[(PathBuf, Part)]) -> Result<Part, MergeError> {
    let (first_path, first) = parts.first().ok_or(MergeError::NoParts)?;
    check_stamps(parts)?;
    // The parts by region, in the order first given.
    let mut groups: Vec<Vec<(&PathBuf, &Part)>> = Vec::new();
    for (path, part) in parts {
        match groups.iter_mut().find(|g| g[0].1.region == part.region) {
            Some(g) => g.push((path, part)),
            None => groups.push(vec![(path, part)]),
        }
    }
    check_tiling(&groups, first.frame)?;
    let expected = runs(&groups[0]);
    for group in &mut groups {
        group.sort_by_key(|(_, p)| samples_of(p).first);
        for pair in group.windows(2) {
            let (a, b) = (samples_of(pair[0].1), samples_of(pair[1].1));
            if b.first < a.first + a.taken {
                return Err(MergeError::Overlap {
                    a: pair[0].0.clone(),
                    b: pair[1].0.clone(),
                    what: format!(
                        "samples {}..{} and {}..{} of region {}",
                        a.first,
                        a.first + a.taken,
                        b.first,
                        b.first + b.taken,
                        show_region(&pair[0].1.region)
                    ),
                });
            }
        }
        let these = runs(group);
        if these != expected {
            return Err(MergeError::UnequalSamples {
                a: first_path.clone(),
                a_samples: show_runs(&expected),
                b: group[0].0.clone(),
                b_samples: show_runs(&these),
            });
        }
    }
    let (width, height) = first.frame;
    let mut channels: Vec<(String, Vec<f32>)> = first
        .channels
        .iter()
        .map(|(name, _)| (name.clone(), vec![0.0; width as usize * height as usize]))
        .collect();
    for group in &groups {
        combine(group, width, &mut channels);
    }
    let taken = expected.iter().map(|(a, b)| b - a).sum();
    let stamp = Stamp {
        samples: Some(SampleCount {
            taken,
            first: expected[0].0,
            spp: samples_of(first).spp,
        }),
        ..first.stamp.clone()
    };
    Ok(Part {
        frame: first.frame,
        region: PixelRegion {
            x0: 0,
            y0: 0,
            x1: width,
            y1: height,
        },
        stamp,
        channels,
    })
}

/// One scene, one set of settings, one frame, one set of channels; no denoised part.
fn check_stamps(parts: &[(PathBuf, Part)]) -> Result<(), MergeError> {
    let (first_path, first) = &parts[0];
    for (path, part) in parts {
        let s = &part.stamp;
        if s.scene.is_none() || s.samples.is_none() {
            return Err(MergeError::NotAPart { path: path.clone() });
        }
        if s.denoised {
            return Err(MergeError::Denoised { path: path.clone() });
        }
        if s.interrupted.is_some() {
            return Err(MergeError::Interrupted { path: path.clone() });
        }
        let names = |p: &Part| p.channels.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(" ");
        let f = &first.stamp;
        let checks: [(&'static str, String, String); 6] = [
            (
                "the frame",
                format!("{}x{}", part.frame.0, part.frame.1),
                format!("{}x{}", first.frame.0, first.frame.1),
            ),
            (
                "the sample sequence",
                format!("{} spp", samples_of(part).spp),
                format!("{} spp", samples_of(first).spp),
            ),
            (
                "the scene's fingerprint",
                s.scene.clone().unwrap_or_default(),
                f.scene.clone().unwrap_or_default(),
            ),
            ("the display", format!("{:?}", s.display), format!("{:?}", f.display)),
            (
                "the denoising",
                format!("{:?} {}", s.denoise, s.display_referred),
                format!("{:?} {}", f.denoise, f.display_referred),
            ),
            ("the channel list", names(part), names(first)),
        ];
        for (what, found, expected) in checks {
            if found != expected {
                return Err(MergeError::Differs {
                    path: path.clone(),
                    first: first_path.clone(),
                    what,
                    found,
                    expected,
                });
            }
        }
    }
    Ok(())
}

/// The regions are disjoint and cover the frame.
fn check_tiling(groups: &[Vec<(&PathBuf, &Part)>], (width, height): (u32, u32)) -> Result<(), MergeError> {
    let mut owner: Vec<u32> = vec![u32::MAX; width as usize * height as usize];
    for (g, group) in groups.iter().enumerate() {
        let r = group[0].1.region;
        for y in r.y0..r.y1 {
            for x in r.x0..r.x1 {
                let cell = &mut owner[(y * width + x) as usize];
                if *cell != u32::MAX {
                    let other = &groups[*cell as usize][0];
                    return Err(MergeError::Overlap {
                        a: other.0.clone(),
                        b: group[0].0.clone(),
                        what: format!(
                            "regions {} and {} share pixel ({x}, {y})",
                            show_region(&other.1.region),
                            show_region(&r)
                        ),
                    });
                }
                *cell = g as u32;
            }
        }
    }
    let missing = owner.iter().filter(|&&o| o == u32::MAX).count() as u64;
    match owner.iter().position(|&o| o == u32::MAX) {
        Some(i) => Err(MergeError::Uncovered {
            missing,
            width,
            height,
            x: i as u32 % width,
            y: i as u32 / width,
        }),
        None => Ok(()),
    }
}

/// Writes one region's combined pixels into the frame's channels (sorted by first sample).
fn combine(group: &[(&PathBuf, &Part)], width: u32, channels: &mut [(String, Vec<f32>)]) {
    let r = group[0].1.region;
    let n = r.width() as usize * r.height() as usize;
    // Each pixel's weight in each part: its own count where adaptive sampling gave one.
    let weights: Vec<Vec<f64>> = group
        .iter()
        .map(|(_, p)| {
            let count = p.channels.iter().find(|(name, _)| sample_count(name));
            match count {
                Some((_, c)) => c.iter().map(|&v| v as f64).collect(),
                None => vec![samples_of(p).taken as f64; n],
            }
        })
        .collect();
    for (c, (name, out)) in channels.iter_mut().enumerate() {
        let values: Vec<&[f32]> = group.iter().map(|(_, p)| p.channels[c].1.as_slice()).collect();
        for i in 0..n {
            let (x, y) = (r.x0 + (i as u32 % r.width()), r.y0 + (i as u32 / r.width()));
            let v = if first_sample_only(name) {
                values[0][i]
            } else if sample_count(name) {
                values.iter().map(|v| v[i]).sum()
            } else {
                let (mut sum, mut total) = (0.0f64, 0.0f64);
                for (v, w) in values.iter().zip(&weights) {
                    sum += w[i] * v[i] as f64;
                    total += w[i];
                }
                if total > 0.0 {
                    (sum / total) as f32
                } else {
                    values[0][i]
                }
            };
            out[(y * width + x) as usize] = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(region: PixelRegion, first: u32, taken: u32, value: f32) -> Part {
        let n = region.width() as usize * region.height() as usize;
        Part {
            frame: (4, 2),
            region,
            stamp: Stamp {
                samples: Some(SampleCount { taken, first, spp: 8 }),
                scene: Some("abc".into()),
                ..Stamp::default()
            },
            channels: vec![("R".into(), vec![value; n])],
        }
    }

    const LEFT: PixelRegion = PixelRegion {
        x0: 0,
        y0: 0,
        x1: 2,
        y1: 2,
    };
    const RIGHT: PixelRegion = PixelRegion {
        x0: 2,
        y0: 0,
        x1: 4,
        y1: 2,
    };

    fn named(parts: Vec<Part>) -> Vec<(PathBuf, Part)> {
        parts
            .into_iter()
            .enumerate()
            .map(|(i, p)| (PathBuf::from(format!("p{i}.exr")), p))
            .collect()
    }

    #[test]
    fn regions_and_ranges_combine_by_sample_count() {
        let parts = named(vec![
            part(LEFT, 0, 2, 1.0),
            part(LEFT, 2, 6, 3.0),
            part(RIGHT, 0, 8, 0.1),
        ]);
        let m = merge(&parts).unwrap();
        assert_eq!(m.channels[0].1, [2.5, 2.5, 0.1, 0.1, 2.5, 2.5, 0.1, 0.1]);
        assert_eq!(m.stamp.samples.unwrap().taken, 8);
    }

    #[test]
    fn bad_sets_of_parts_are_named() {
        let gap = merge(&named(vec![part(LEFT, 0, 8, 1.0)])).unwrap_err();
        assert!(
            matches!(
                gap,
                MergeError::Uncovered {
                    missing: 4,
                    x: 2,
                    y: 0,
                    ..
                }
            ),
            "{gap}"
        );
        let overlap = merge(&named(vec![
            part(LEFT, 0, 4, 1.0),
            part(LEFT, 2, 4, 1.0),
            part(RIGHT, 0, 6, 1.0),
        ]));
        assert!(matches!(overlap, Err(MergeError::Overlap { .. })));
        let unequal = merge(&named(vec![part(LEFT, 0, 8, 1.0), part(RIGHT, 0, 4, 1.0)]));
        assert!(matches!(unequal, Err(MergeError::UnequalSamples { .. })));
        let mut other = part(RIGHT, 0, 8, 1.0);
        other.stamp.scene = Some("abd".into());
        let differs = merge(&named(vec![part(LEFT, 0, 8, 1.0), other])).unwrap_err();
        assert!(differs.to_string().contains("fingerprint"), "{differs}");
        let mut plain = part(LEFT, 0, 8, 1.0);
        plain.stamp = Stamp::default();
        assert!(matches!(merge(&named(vec![plain])), Err(MergeError::NotAPart { .. })));
    }
}
