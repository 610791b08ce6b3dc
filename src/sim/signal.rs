//! Measures read off a finished time series: its turning points, how far
//! its swings are from symmetric about rest, and its observed frequency.

/// The least |offset| (in cycle half-ranges) that counts as a non-symmetric
/// oscillation. A decaying sinusoid, or a linear beam's sum of modes, scores
/// below 0.003; the mechanism's nonlinearity gives several hundredths.
pub const ASYMMETRY_THRESHOLD: f64 = 0.02;

/// A turning point counts once the signal has come back from it by this
/// fraction of its whole range, so ripples of the higher beam modes do not
/// split a swing in two.
pub const TURN_FRACTION: f64 = 0.05;

/// A turning point of a signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Turn {
    Max,
    Min,
}

/// The alternating maxima and minima of `x` that stand out: a turning
/// point counts once the signal has come back from it by more than
/// `fraction` of the whole range of `x`. The first sample is one when the
/// signal moves away from it (a run released from rest starts at one); the
/// last extreme is not, since the signal never comes back from it.
/// Returns (sample index, kind).
pub fn turning_points(x: &[f64], fraction: f64) -> Vec<(usize, Turn)> {
    let mut out = Vec::new();
    if x.len() < 3 || x.iter().any(|v| !v.is_finite()) {
        return out;
    }
    let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let eps = fraction * (hi - lo);
    if eps <= 0.0 || eps.is_nan() {
        return out;
    }
    // +1 rising (looking for a maximum), -1 falling, 0 not yet known
    let mut dir = 0i8;
    let (mut imax, mut imin) = (0usize, 0usize);
    for i in 1..x.len() {
        if dir >= 0 && x[i] > x[imax] {
            imax = i;
        }
        if dir <= 0 && x[i] < x[imin] {
            imin = i;
        }
        if dir >= 0 && x[imax] - x[i] > eps {
            out.push((imax, Turn::Max));
            dir = -1;
            imin = i;
        } else if dir <= 0 && x[i] - x[imin] > eps {
            out.push((imin, Turn::Min));
            dir = 1;
            imax = i;
        }
    }
    out
}

/// How far an oscillation is from symmetric, measured cycle by cycle.
///
/// A cycle runs from one turning point to the next of the same kind
/// (maximum to maximum, or minimum to minimum; both families are used and
/// averaged, which cancels the bias of a decaying amplitude to first order).
/// Over each cycle, with `d = x - rest`: `mean` is the time mean of `d`,
/// `mid` the midpoint of its range (the two bounding turns averaged, and the
/// opposite turn between them), `half` its half-range. Summed over the
/// cycles of a family, each measure is a ratio of sums, so large swings weigh
/// more than small ones.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Asymmetry {
    /// `sum(mean) / sum(half)`: where the oscillation is centred against its
    /// rest value, in half-ranges. 0 for an oscillation symmetric about its
    /// rest value; negative when it swings about a centre below it.
    pub offset: f64,
    /// `sum(mean - mid) / sum(half)`: the mean against the midpoint of the
    /// range, in half-ranges. 0 for a shape symmetric about its own centre,
    /// blind to a shifted centre.
    pub shape: f64,
    /// Cycles measured (both families).
    pub cycles: usize,
}

impl Asymmetry {
    /// Whether the offset says non-symmetric (|offset| >= [`ASYMMETRY_THRESHOLD`]).
    pub fn is_non_symmetric(&self) -> bool {
        self.offset.abs() >= ASYMMETRY_THRESHOLD
    }
}

/// The [`Asymmetry`] of `x(t)` about `rest` (per sample; `None`: 0).
/// `None` when the signal has no complete cycle.
pub fn asymmetry(t: &[f64], x: &[f64], rest: Option<&[f64]>) -> Option<Asymmetry> {
    let n = t.len().min(x.len());
    let d: Vec<f64> = (0..n)
        .map(|k| x[k] - rest.and_then(|r| r.get(k).copied()).unwrap_or(0.0))
        .collect();
    let turns = turning_points(&d, TURN_FRACTION);
    let mut offsets = Vec::new();
    let mut shapes = Vec::new();
    let mut cycles = 0;
    for kind in [Turn::Max, Turn::Min] {
        let (mut s_mean, mut s_shape, mut s_half) = (0.0, 0.0, 0.0);
        for j in 0..turns.len().saturating_sub(2) {
            let (a, ka) = turns[j];
            let (m, _) = turns[j + 1];
            let (b, _) = turns[j + 2];
            if ka != kind || b <= a {
                continue;
            }
            let mut area = 0.0;
            for k in a..b {
                area += 0.5 * (d[k] + d[k + 1]) * (t[k + 1] - t[k]);
            }
            let mean = area / (t[b] - t[a]);
            let outer = 0.5 * (d[a] + d[b]);
            let inner = d[m];
            s_mean += mean;
            s_shape += mean - 0.5 * (outer + inner);
            s_half += 0.5 * (outer - inner).abs();
            cycles += 1;
        }
        if s_half > 0.0 {
            offsets.push(s_mean / s_half);
            shapes.push(s_shape / s_half);
        }
    }
    if offsets.is_empty() {
        return None;
    }
    let avg = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    Some(Asymmetry {
        offset: avg(&offsets),
        shape: avg(&shapes),
        cycles,
    })
}

/// The oscillation frequency of `x(t)` about zero from its turning points:
/// half-cycles counted over the time between the first and the last, Hz.
pub fn observed_frequency(t: &[f64], x: &[f64]) -> Option<f64> {
    let turns = turning_points(x, TURN_FRACTION);
    if turns.len() < 3 {
        return None;
    }
    let t0 = t[turns[0].0];
    let t1 = t[turns[turns.len() - 1].0];
    (t1 > t0).then(|| (turns.len() - 1) as f64 / (2.0 * (t1 - t0)))
}
