//! The even time grid a run's samples are put on, by linear interpolation
//! between the rows read.

use super::import::{ImportError, Row};

/// The even grid the samples are put on.
pub(super) struct Grid {
    pub t0: f64,
    pub dt: f64,
    pub n: usize,
}

impl Grid {
    pub fn new(t0: f64, t1: f64, rate: f64) -> Grid {
        let dt = 1.0 / rate;
        Grid {
            t0,
            dt,
            n: ((t1 - t0) / dt + 1e-9).floor() as usize + 1,
        }
    }

    /// For each grid time: the index of the row at or before it and the
    /// interpolation weight towards the next.
    fn weights(&self, rows: &[Row]) -> Vec<(usize, f64)> {
        let mut j = 0;
        (0..self.n)
            .map(|k| {
                let t = self.t0 + k as f64 * self.dt;
                while j + 2 < rows.len() && rows[j + 1].t <= t {
                    j += 1;
                }
                let (a, b) = (&rows[j], &rows[(j + 1).min(rows.len() - 1)]);
                let lam = if b.t > a.t {
                    ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (j, lam)
            })
            .collect()
    }

    pub fn resample3(&self, rows: &[Row], f: impl Fn(&Row) -> [f64; 3]) -> Vec<[f64; 3]> {
        self.weights(rows)
            .into_iter()
            .map(|(j, lam)| {
                let a = f(&rows[j]);
                let b = f(&rows[(j + 1).min(rows.len() - 1)]);
                [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * lam)
            })
            .collect()
    }
}

/// The speed column on the grid: rows without a speed are interpolated
/// between those with one; none at all is an error.
pub(super) fn speed_series(rows: &[Row], grid: &Grid) -> Result<Vec<f64>, ImportError> {
    let known: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| r.speed.map(|v| (r.t, v)))
        .collect();
    if known.is_empty() {
        return Err(ImportError::whole(
            "the speed_mps column is empty on every line; leave it out or fill it",
        ));
    }
    let ts: Vec<f64> = known.iter().map(|k| k.0).collect();
    let vs: Vec<f64> = known.iter().map(|k| k.1).collect();
    Ok((0..grid.n)
        .map(|k| crate::measured::interp(&ts, &vs, grid.t0 + k as f64 * grid.dt))
        .collect())
}
