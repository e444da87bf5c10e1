//! Grids of requests: the apex heights and velocities a gain table covers.
//!
//! An axis is written `START:STOP:STEP` (STOP included when it lies on the
//! grid, to 1e-9 of a step) or as a list `0.5,0.8,1.1`. Range values are
//! `START + i STEP`, rounded to the decimals written in the range (so
//! `0.5:1.5:0.05` gives `0.65`, not `0.6500000000000001`), and printed with
//! the shortest representation that reads back exactly.
//!
//! A [`Shard`] is one share of a grid's height rows, for a table solved in
//! pieces and merged.

use crate::ErrorClass;
use serde::Serialize;

/// Most cells a grid may have without `force` ([`Grid::new`]).
pub const MAX_CELLS: usize = 1_000_000;

/// Most values one range may expand to (`force` or not).
pub const MAX_AXIS: usize = 100_000_000;

/// Why an axis or grid was refused. Every message but
/// [`GridError::TooLarge`]'s starts with the name of the axis, as given
/// to [`Axis::parse`].
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GridError {
    /// The text is neither a range nor a list of numbers.
    #[error("{axis} `{text}` is not a range START:STOP:STEP or a list a,b,c of numbers: {why}")]
    Malformed {
        axis: &'static str,
        text: String,
        why: String,
    },
    /// A bound, step or value is NaN or infinite.
    #[error("{axis} `{text}`: every number must be finite")]
    NonFinite { axis: &'static str, text: String },
    /// The step of a range is zero or negative.
    #[error("{axis} `{text}`: the step must be > 0 (write the range from low to high)")]
    BadStep { axis: &'static str, text: String },
    /// STOP lies below START.
    #[error("{axis} `{text}`: the range is inverted (STOP < START)")]
    Inverted { axis: &'static str, text: String },
    /// A list that is not strictly increasing.
    #[error("{axis} `{text}`: list values must be strictly increasing")]
    NotIncreasing { axis: &'static str, text: String },
    /// More cells than [`MAX_CELLS`] without `force`.
    #[error("the grid has {cells} cells, more than {MAX_CELLS}")]
    TooLarge { cells: usize },
}

/// Every grid error is bad input: the axes as written, or a grid too large.
impl ErrorClass for GridError {
    fn is_input(&self) -> bool {
        true
    }
}

/// One axis of a grid.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Axis {
    /// The text it was parsed from.
    pub spec: String,
    /// The values, strictly increasing.
    pub values: Vec<f64>,
}

impl Axis {
    /// Parses the axis named `axis` from `text`; the name starts the
    /// messages of its errors (the command line names the option it read).
    pub fn parse(axis: &'static str, text: &str) -> Result<Axis, GridError> {
        let malformed = |why: &str| GridError::Malformed {
            axis,
            text: text.to_owned(),
            why: why.to_owned(),
        };
        let trimmed = text.trim();
        if trimmed.is_empty() {
            return Err(malformed("it is empty"));
        }
        let number = |s: &str| -> Result<f64, GridError> {
            let v: f64 = s
                .trim()
                .parse()
                .map_err(|_| malformed(&format!("`{}` is not a number", s.trim())))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(GridError::NonFinite {
                    axis,
                    text: text.to_owned(),
                })
            }
        };
        let values = if trimmed.contains(':') {
            let parts: Vec<&str> = trimmed.split(':').collect();
            if parts.len() != 3 {
                return Err(malformed("a range has three parts"));
            }
            let (start, stop, step) = (number(parts[0])?, number(parts[1])?, number(parts[2])?);
            if step <= 0.0 {
                return Err(GridError::BadStep {
                    axis,
                    text: text.to_owned(),
                });
            }
            if stop < start {
                return Err(GridError::Inverted {
                    axis,
                    text: text.to_owned(),
                });
            }
            let span = (stop - start) / step;
            if span > MAX_AXIS as f64 {
                return Err(malformed(&format!(
                    "it has more than {MAX_AXIS} values; coarsen the step"
                )));
            }
            let n = (span + 1e-9).floor() as usize + 1;
            // Round to the most decimals written; exponent notation anywhere
            // turns rounding off.
            let decimals = parts
                .iter()
                .map(|p| decimals(p))
                .collect::<Option<Vec<u32>>>()
                .map(|d| d.into_iter().max().unwrap_or(0));
            (0..n)
                .map(|i| round_to(start + i as f64 * step, decimals))
                .collect()
        } else {
            let values = trimmed
                .split(',')
                .map(number)
                .collect::<Result<Vec<f64>, _>>()?;
            if values.windows(2).any(|w| w[1] <= w[0]) {
                return Err(GridError::NotIncreasing {
                    axis,
                    text: text.to_owned(),
                });
            }
            values
        };
        Ok(Axis {
            spec: text.to_owned(),
            values,
        })
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether the axis has no values (never, once parsed).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// Decimal places written in a number, if it is plain decimal notation
/// (`None` for exponent notation: then values are not rounded).
fn decimals(s: &str) -> Option<u32> {
    let s = s.trim();
    if s.contains(['e', 'E']) {
        return None;
    }
    Some(s.split_once('.').map_or(0, |(_, f)| f.len() as u32))
}

fn round_to(v: f64, decimals: Option<u32>) -> f64 {
    match decimals {
        Some(d) if d <= 15 => {
            let scale = 10f64.powi(d as i32);
            let r = (v * scale).round() / scale;
            if r == 0.0 {
                0.0
            } else {
                r
            }
        }
        _ => v,
    }
}

/// A grid of requests: every height with every velocity.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Grid {
    /// Desired apex heights `h_d` (m).
    pub heights: Axis,
    /// Desired apex velocities `v_d` (m/s).
    pub vels: Axis,
}

impl Grid {
    /// The grid of `heights × vels`, refused above [`MAX_CELLS`] unless
    /// `force`.
    pub fn new(heights: Axis, vels: Axis, force: bool) -> Result<Grid, GridError> {
        let cells = heights.len().saturating_mul(vels.len());
        if cells > MAX_CELLS && !force {
            return Err(GridError::TooLarge { cells });
        }
        Ok(Grid { heights, vels })
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.heights.len() * self.vels.len()
    }
}

/// One share of a grid's height rows: `index` of `count` (1-based), a
/// contiguous block of rows, so that the shares joined in order are the
/// whole table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct Shard {
    /// Which share, from 1.
    pub index: usize,
    /// How many shares.
    pub count: usize,
}

impl Shard {
    /// The whole grid.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Parses `I/N` with `1 ≤ I ≤ N`.
    pub fn parse(text: &str) -> Option<Shard> {
        let (i, n) = text.split_once('/')?;
        let (index, count) = (i.trim().parse().ok()?, n.trim().parse().ok()?);
        (1 <= index && index <= count).then_some(Shard { index, count })
    }

    /// The height rows of this share, of `nh` in all.
    pub fn rows(&self, nh: usize) -> std::ops::Range<usize> {
        (self.index - 1) * nh / self.count..self.index * nh / self.count
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_stop_on_the_grid_and_round() {
        let a = Axis::parse("heights", "0.5:1.5:0.05").unwrap();
        assert_eq!(a.len(), 21);
        assert_eq!(a.values[3], 0.65);
        assert_eq!(*a.values.last().unwrap(), 1.5);
        let v = Axis::parse("vels", "-1.5:1.5:0.1").unwrap();
        assert_eq!(v.len(), 31);
        assert_eq!(v.values[15], 0.0);
        assert!(v.values[15].is_sign_positive());
        assert_eq!(v.values[16], 0.1);
        // STOP off the grid is not included.
        assert_eq!(
            Axis::parse("vels", "0:1:0.3").unwrap().values,
            [0.0, 0.3, 0.6, 0.9]
        );
        // A single value.
        assert_eq!(Axis::parse("vels", "0.5:0.5:0.1").unwrap().values, [0.5]);
        assert_eq!(
            Axis::parse("vels", "0.5,0.8,1.1").unwrap().values,
            [0.5, 0.8, 1.1]
        );
    }

    #[test]
    fn bad_axes_are_refused() {
        use GridError::*;
        let kind = |t: &str| Axis::parse("heights", t).unwrap_err();
        assert!(matches!(kind("1.5:0.5:0.1"), Inverted { .. }));
        assert!(matches!(kind("0.5:1.5:0"), BadStep { .. }));
        assert!(matches!(kind("0.5:1.5:-0.1"), BadStep { .. }));
        assert!(matches!(kind("nan:1.5:0.1"), NonFinite { .. }));
        assert!(matches!(kind("0.5:inf:0.1"), NonFinite { .. }));
        assert!(matches!(kind(""), Malformed { .. }));
        assert!(matches!(kind("0.5:1.5"), Malformed { .. }));
        assert!(matches!(kind("a,b"), Malformed { .. }));
        assert!(matches!(kind("0.5,0.5"), NotIncreasing { .. }));
        assert!(matches!(kind("0:1:1e-9"), Malformed { .. }));
        // One long axis is fine for the grid check with force.
        let long = Axis::parse("vels", "0:2:0.000001").unwrap();
        assert_eq!(long.len(), 2_000_001);
        let one = Axis::parse("heights", "1").unwrap();
        assert!(Grid::new(one.clone(), long.clone(), true).is_ok());
        assert!(matches!(Grid::new(one, long, false), Err(TooLarge { .. })));
        let big = Grid::new(
            Axis::parse("heights", "0:999:1").unwrap(),
            Axis::parse("vels", "0:1000:1").unwrap(),
            false,
        );
        assert!(matches!(big, Err(TooLarge { cells: 1_001_000 })));
    }
}
