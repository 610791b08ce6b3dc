//! How numbers are written in the READMEs and CSV tables: one place for the
//! fixed-decimal, "n/a" and exponent forms the writers share.

/// Three decimals.
pub fn f3(v: f64) -> String {
    format!("{v:.3}")
}

/// Four decimals.
pub fn f4(v: f64) -> String {
    format!("{v:.4}")
}

/// Four decimals, or "n/a".
pub fn o4(v: Option<f64>) -> String {
    v.map(f4).unwrap_or_else(|| "n/a".into())
}

/// A number for a table: 4 significant digits, or "n/a".
pub fn sig4(v: Option<f64>) -> String {
    match v {
        None => "n/a".into(),
        Some(0.0) => "0".into(),
        Some(x) if !x.is_finite() => format!("{x}"),
        Some(x) => {
            let mag = x.abs().log10().floor() as i32;
            if (-3..5).contains(&mag) {
                let decimals = (3 - mag).max(0) as usize;
                format!("{x:.decimals$}")
            } else {
                format!("{x:.3e}")
            }
        }
    }
}

/// Three decimals with the sign always written.
pub fn signed3(v: f64) -> String {
    format!("{v:+.3}")
}

/// `part` as a percentage of `whole` with one decimal, or "n/a" when
/// `whole` is not positive.
pub fn pct(part: f64, whole: f64) -> String {
    if whole > 0.0 {
        format!("{:.1} %", 100.0 * part / whole)
    } else {
        "n/a".into()
    }
}

/// A CSV cell: the shortest exponent form that reads back exactly, or
/// empty for no value.
pub fn csv_opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:e}")).unwrap_or_default()
}

/// A value as a study file would write it: exponent form when very small
/// or large, four decimals otherwise.
pub fn study_number(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e4) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_significant_digits() {
        assert_eq!(sig4(None), "n/a");
        assert_eq!(sig4(Some(0.0)), "0");
        assert_eq!(sig4(Some(1.23456)), "1.235");
        assert_eq!(sig4(Some(-0.012345)), "-0.01235");
        assert_eq!(sig4(Some(12345.6)), "12346");
        assert_eq!(sig4(Some(2.5e-5)), "2.500e-5");
        assert_eq!(sig4(Some(f64::INFINITY)), "inf");
    }

    #[test]
    fn fixed_forms() {
        assert_eq!(f3(1.23456), "1.235");
        assert_eq!(f4(1.0), "1.0000");
        assert_eq!(o4(None), "n/a");
        assert_eq!(o4(Some(0.5)), "0.5000");
        assert_eq!(signed3(0.25), "+0.250");
        assert_eq!(signed3(-0.25), "-0.250");
    }

    #[test]
    fn percentages() {
        assert_eq!(pct(1.0, 4.0), "25.0 %");
        assert_eq!(pct(1.0, 0.0), "n/a");
    }

    #[test]
    fn csv_cells_read_back() {
        assert_eq!(csv_opt(None), "");
        let x = 0.1 + 0.2;
        assert_eq!(csv_opt(Some(x)).parse::<f64>().unwrap(), x);
        assert_eq!(csv_opt(Some(1.5)), "1.5e0");
    }

    #[test]
    fn study_numbers() {
        assert_eq!(study_number(0.0), "0.0000");
        assert_eq!(study_number(0.5), "0.5000");
        assert_eq!(study_number(1e-3), "1.000e-3");
        assert_eq!(study_number(2e4), "2.000e4");
    }
}
