//! The axes of a panel: the span the data need, the log scale, the ticks
//! and their labels, and long series thinned to what a pixel column shows.

use super::model::YScale;

/// Thin a series to at most two points (its least and its largest, in
/// order) per bucket of consecutive samples; short series pass unchanged.
pub fn decimate(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if buckets == 0 || n <= 2 * buckets {
        return x.iter().zip(y).map(|(&a, &b)| (a, b)).collect();
    }
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for b in 0..buckets {
        let lo = b * n / buckets;
        let hi = ((b + 1) * n / buckets).max(lo + 1);
        let (mut imin, mut imax) = (lo, lo);
        for k in lo..hi {
            if y[k] < y[imin] {
                imin = k;
            }
            if y[k] > y[imax] {
                imax = k;
            }
        }
        let (first, second) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push((x[first], y[first]));
        if second != first {
            out.push((x[second], y[second]));
        }
    }
    if let (Some(&last), Some(&(lx, _))) = (x.get(n - 1), out.last()) {
        if lx != last {
            out.push((last, y[n - 1]));
        }
    }
    out
}

/// The value as drawn on a y axis.
pub(super) fn to_axis(scale: YScale, v: f64) -> f64 {
    match scale {
        YScale::Linear => v,
        YScale::Log10 { floor } => v.max(floor).log10(),
    }
}

/// Whether a value can be drawn on an axis (finite, and above a log floor).
pub(super) fn drawable(scale: YScale, v: f64) -> bool {
    match scale {
        YScale::Linear => v.is_finite(),
        YScale::Log10 { floor } => v.is_finite() && v >= floor,
    }
}

/// The thinned line in axis units, broken where it cannot be drawn (a
/// non-finite value, or below a log axis's floor).
pub(super) fn segments(
    x: &[f64],
    y: &[f64],
    scale: YScale,
    buckets: usize,
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for (px, py) in decimate(x, y, buckets) {
        if drawable(scale, py) && px.is_finite() {
            if !open {
                out.push(Vec::new());
                open = true;
            }
            if let Some(seg) = out.last_mut() {
                seg.push((px, to_axis(scale, py)));
            }
        } else {
            open = false;
        }
    }
    out
}

/// The span of finite values, padded; never empty.
pub(super) fn span(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let width = hi - lo;
    if width <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - d, hi + d);
    }
    (lo - pad * width, hi + pad * width)
}

/// A tick label on an axis spanning `span`: short, without trailing zeros,
/// with a true minus sign; a value within 1e-9 of the span of zero is 0.
pub fn format_tick(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span.abs() || !v.is_finite() {
        return "0".into();
    }
    let a = v.abs();
    let s = if !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else {
        let decimals = (3.0 - a.log10().floor()).clamp(0.0, 6.0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if s == "-0" {
        "0".into()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// `10` with a superscript exponent, e.g. "10⁻³".
pub fn decade(exponent: i64) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if exponent < 0 {
        s.push('⁻');
    }
    for c in exponent.unsigned_abs().to_string().chars() {
        s.push(SUP[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}
