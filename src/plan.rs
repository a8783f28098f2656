//! How one render is split into parts that machines render apart and `merge` puts back
//! together: a grid of regions of the frame times ranges of the sample sequence. The split
//! lives here alone; the CLI's `plan` prints it for drivers (the farm) to hand out.

use crate::render::PixelRegion;

/// How to split: `columns × rows` regions, each in `sample_parts` ranges of samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Split {
    pub columns: u32,
    pub rows: u32,
    pub sample_parts: u32,
}

impl Default for Split {
    fn default() -> Self {
        Split {
            columns: 1,
            rows: 1,
            sample_parts: 1,
        }
    }
}

/// One part of a render: a region (`None`: the whole frame) and a sample range (`None`: all).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Part {
    pub region: Option<PixelRegion>,
    pub samples: Option<[u32; 2]>,
}

impl Part {
    /// The `render` arguments that make this part.
    pub fn args(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(r) = self.region {
            out.push("--region".into());
            out.push(format!("{},{},{},{}", r.x0, r.y0, r.x1, r.y1));
        }
        if let Some([a, b]) = self.samples {
            out.push("--samples".into());
            out.push(format!("{a}..{b}"));
        }
        out
    }
}

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum PlanError {
    #[error("a split needs at least one region and one sample part, found {columns}x{rows} regions and {sample_parts} sample parts")]
    Empty { columns: u32, rows: u32, sample_parts: u32 },
    #[error("{columns}x{rows} regions do not fit a {width}x{height} frame (at most one region per pixel)")]
    TooManyRegions {
        columns: u32,
        rows: u32,
        width: u32,
        height: u32,
    },
    #[error("{sample_parts} sample parts do not fit {spp} samples per pixel (at most one part per sample)")]
    TooManySampleParts { sample_parts: u32, spp: u32 },
}

/// `n` near-equal runs of `0..len`.
fn cuts(len: u32, n: u32) -> Vec<[u32; 2]> {
    let at = |i: u32| (len as u64 * i as u64 / n as u64) as u32;
    (0..n).map(|i| [at(i), at(i + 1)]).collect()
}

/// The parts of a `width × height`, `spp`-sample render split as `split` says: regions row by
/// row from the top, each region's sample ranges in order. A split of one region (or one
/// range) leaves the region (or the range) out of the parts' arguments.
pub fn plan(width: u32, height: u32, spp: u32, split: Split) -> Result<Vec<Part>, PlanError> {
    let Split {
        columns,
        rows,
        sample_parts,
    } = split;
    if columns == 0 || rows == 0 || sample_parts == 0 {
        return Err(PlanError::Empty {
            columns,
            rows,
            sample_parts,
        });
    }
    if columns > width || rows > height {
        return Err(PlanError::TooManyRegions {
            columns,
            rows,
            width,
            height,
        });
    }
    if sample_parts > spp {
        return Err(PlanError::TooManySampleParts { sample_parts, spp });
    }
    let whole = columns == 1 && rows == 1;
    let mut parts = Vec::new();
    for [y0, y1] in cuts(height, rows) {
        for [x0, x1] in cuts(width, columns) {
            for samples in cuts(spp, sample_parts) {
                parts.push(Part {
                    region: (!whole).then_some(PixelRegion { x0, y0, x1, y1 }),
                    samples: (sample_parts > 1).then_some(samples),
                });
            }
        }
    }
    Ok(parts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parts_tile_the_frame_and_the_samples() {
        let split = Split {
            columns: 3,
            rows: 2,
            sample_parts: 4,
        };
        let parts = plan(100, 51, 10, split).unwrap();
        assert_eq!(parts.len(), 24);
        let area: u32 = parts
            .iter()
            .filter(|p| p.samples.unwrap()[0] == 0)
            .map(|p| p.region.unwrap().width() * p.region.unwrap().height())
            .sum();
        assert_eq!(area, 100 * 51);
        let ranges: Vec<[u32; 2]> = parts[..4].iter().map(|p| p.samples.unwrap()).collect();
        assert_eq!(ranges, [[0, 2], [2, 5], [5, 7], [7, 10]]);
        assert_eq!(
            parts[23].region.unwrap(),
            PixelRegion {
                x0: 66,
                y0: 25,
                x1: 100,
                y1: 51
            }
        );
        assert_eq!(parts[5].args(), ["--region", "33,0,66,25", "--samples", "2..5"]);
        assert_eq!(plan(8, 8, 4, Split::default()).unwrap()[0].args(), Vec::<String>::new());
    }

    #[test]
    fn impossible_splits_are_refused() {
        let split = |columns, rows, sample_parts| Split {
            columns,
            rows,
            sample_parts,
        };
        assert!(matches!(
            plan(4, 4, 4, split(5, 1, 1)),
            Err(PlanError::TooManyRegions { .. })
        ));
        assert!(matches!(
            plan(4, 4, 4, split(1, 1, 5)),
            Err(PlanError::TooManySampleParts { .. })
        ));
        assert!(matches!(plan(4, 4, 4, split(0, 1, 1)), Err(PlanError::Empty { .. })));
    }
}
