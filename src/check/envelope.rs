//! The worst case over the population per chute position: the chute cut into
//! bins of `bin_m`, and per bin the highest filtered G, speed, time without any
//! contact and height on the wall that any ride reached there, with the case
//! that reached it. Ties go to the lower case index, so the envelope does not
//! depend on the order rides finish in (nor on the thread count).

use crate::geometry::Axis;
use crate::sim::Ride;
use serde::Serialize;

/// The bins of one chute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bins {
    pub bin_m: f64,
    pub count: usize,
}

impl Bins {
    pub fn new(length_m: f64, bin_m: f64) -> Bins {
        Bins {
            bin_m,
            count: ((length_m / bin_m).ceil() as usize).max(1),
        }
    }

    /// The bin holding chute length `s` (clamped to the chute).
    pub fn of(&self, s_m: f64) -> usize {
        // The cast truncates, which is the floor for the non-negative values
        // left after `max`; `floor` itself is a libm call on baseline x86-64
        // and was a third of binning a ride.
        ((s_m / self.bin_m).max(0.0) as usize).min(self.count - 1)
    }
}

/// One ride's maxima per bin; `NEG_INFINITY` where it never was.
#[derive(Debug, Clone, PartialEq)]
pub struct RideBins {
    pub g: Vec<f64>,
    pub speed_mps: Vec<f64>,
    pub airborne_s: Vec<f64>,
    pub wall_angle_deg: Vec<f64>,
}

impl RideBins {
    /// Bins `ride` (G filtered per step in `g_filtered`).
    pub fn of(ride: &Ride, g_filtered: &[f64], bins: &Bins) -> RideBins {
        let n = bins.count;
        let mut out = RideBins {
            g: vec![f64::NEG_INFINITY; n],
            speed_mps: vec![f64::NEG_INFINITY; n],
            airborne_s: vec![f64::NEG_INFINITY; n],
            wall_angle_deg: vec![f64::NEG_INFINITY; n],
        };
        let st = &ride.steps;
        for (&s, &g) in st.s_m.iter().zip(g_filtered) {
            let b = bins.of(s);
            out.g[b] = out.g[b].max(g);
            out.airborne_s[b] = out.airborne_s[b].max(0.0);
        }
        // Each bin a flight crosses gets that whole flight's duration, the
        // figure the airborne rule judges: a bin's own share of a 0.3 s
        // flight is a few hundredths, and would sit far under the limit.
        for (i, j, duration) in crate::safety::zones::flights(ride) {
            for &s in &st.s_m[i..=j] {
                let b = bins.of(s);
                out.airborne_s[b] = out.airborne_s[b].max(duration);
            }
        }
        let se = &ride.series;
        for k in 0..se.len() {
            let b = bins.of(se.s_m[k]);
            out.speed_mps[b] = out.speed_mps[b].max(se.speed_mps[k]);
            out.wall_angle_deg[b] = out.wall_angle_deg[b].max(se.wall_angle_deg[k].abs());
        }
        out
    }
}

/// A worst value and the case that reached it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Worst {
    pub value: f64,
    pub case: usize,
}

impl Worst {
    const NONE: Worst = Worst {
        value: f64::NEG_INFINITY,
        case: usize::MAX,
    };

    fn offer(&mut self, value: f64, case: usize) {
        if value > self.value || (value == self.value && case < self.case) {
            *self = Worst { value, case };
        }
    }

    fn get(&self) -> Option<Worst> {
        (self.value > f64::NEG_INFINITY).then_some(*self)
    }
}

/// The population's worst cases per bin, filled ride by ride.
#[derive(Debug, Clone)]
pub struct Envelope {
    bins: Bins,
    g: Vec<Worst>,
    speed: Vec<Worst>,
    airborne: Vec<Worst>,
    wall: Vec<Worst>,
}

impl Envelope {
    pub fn new(bins: Bins) -> Envelope {
        let v = || vec![Worst::NONE; bins.count];
        Envelope {
            bins,
            g: v(),
            speed: v(),
            airborne: v(),
            wall: v(),
        }
    }

    /// Adds case `case`'s bins.
    pub fn add(&mut self, case: usize, r: &RideBins) {
        let pairs = [
            (&mut self.g, &r.g),
            (&mut self.speed, &r.speed_mps),
            (&mut self.airborne, &r.airborne_s),
            (&mut self.wall, &r.wall_angle_deg),
        ];
        for (acc, v) in pairs {
            for (a, &x) in acc.iter_mut().zip(v) {
                a.offer(x, case);
            }
        }
    }

    /// The finished envelope, with bin centres located on `axis`.
    pub fn finish(&self, axis: &Axis) -> EnvelopeOut {
        let n = self.bins.count;
        let h = self.bins.bin_m;
        let len = axis.length_m();
        let centre = |k: usize| ((k as f64 + 0.5) * h).min(len);
        let pts: Vec<_> = (0..n).map(|k| axis.point_at(centre(k))).collect();
        let col = |v: &[Worst]| Column {
            value: v.iter().map(|w| w.get().map(|w| w.value)).collect(),
            case: v.iter().map(|w| w.get().map(|w| w.case)).collect(),
        };
        EnvelopeOut {
            bin_m: h,
            from_m: (0..n).map(|k| k as f64 * h).collect(),
            to_m: (0..n).map(|k| ((k + 1) as f64 * h).min(len)).collect(),
            x_m: pts.iter().map(|p| p.x).collect(),
            y_m: pts.iter().map(|p| p.y).collect(),
            z_m: pts.iter().map(|p| p.z).collect(),
            g_filtered: col(&self.g),
            speed_mps: col(&self.speed),
            airborne_s: col(&self.airborne),
            wall_angle_deg: col(&self.wall),
        }
    }
}

/// A worst value per bin and its case; null where no ride reached the bin.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Column {
    pub value: Vec<Option<f64>>,
    pub case: Vec<Option<usize>>,
}

/// The envelope as written out: one entry per bin in every array.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeOut {
    pub bin_m: f64,
    /// Where each bin starts and ends (chute length, m).
    pub from_m: Vec<f64>,
    pub to_m: Vec<f64>,
    /// The axis point at each bin's centre (m), for drawing.
    pub x_m: Vec<f64>,
    pub y_m: Vec<f64>,
    pub z_m: Vec<f64>,
    /// Highest filtered G (g).
    pub g_filtered: Column,
    /// Highest speed (m/s).
    pub speed_mps: Column,
    /// Longest time with no contact at all inside the bin (s).
    pub airborne_s: Column,
    /// Highest climb up the wall, from the bottom, either side (degrees).
    pub wall_angle_deg: Column,
}

/// A stretch of the chute where one case has the highest G.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Governing {
    pub from_m: f64,
    pub to_m: f64,
    pub case: usize,
    /// Highest filtered G in the stretch (g).
    pub peak_g: f64,
}

impl EnvelopeOut {
    /// Consecutive bins with the same governing case for G, merged.
    pub fn governing(&self) -> Vec<Governing> {
        let mut out: Vec<Governing> = Vec::new();
        for k in 0..self.from_m.len() {
            let (Some(case), Some(g)) = (self.g_filtered.case[k], self.g_filtered.value[k]) else {
                continue;
            };
            match out.last_mut() {
                Some(last) if last.case == case && (last.to_m - self.from_m[k]).abs() < 1e-9 => {
                    last.to_m = self.to_m[k];
                    last.peak_g = last.peak_g.max(g);
                }
                _ => out.push(Governing {
                    from_m: self.from_m[k],
                    to_m: self.to_m[k],
                    case,
                    peak_g: g,
                }),
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worst_takes_the_higher_value_and_on_a_tie_the_lower_case() {
        let mut w = Worst::NONE;
        assert_eq!(w.get(), None);
        w.offer(2.0, 5);
        w.offer(1.0, 1);
        w.offer(2.0, 3);
        w.offer(2.0, 4);
        assert_eq!(
            w.get(),
            Some(Worst {
                value: 2.0,
                case: 3
            })
        );
    }

    #[test]
    fn bins_cover_the_chute_and_clamp_beyond_it() {
        let b = Bins::new(10.2, 0.5);
        assert_eq!(b.count, 21);
        assert_eq!(b.of(-0.1), 0);
        assert_eq!(b.of(0.49), 0);
        assert_eq!(b.of(0.5), 1);
        assert_eq!(b.of(10.2), 20);
        assert_eq!(b.of(99.0), 20);
    }
}
