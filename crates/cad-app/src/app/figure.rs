//! The one way the window writes a measured figure: bounded in length whatever the value, so no
//! label can widen a panel (an exploded cloth's energy is `1.2e17 J`, not 300 digits).

/// Magnitude from which a figure is written in scientific notation.
const SCIENTIFIC_FROM: f64 = 1e6;

/// `value` with `decimals` decimals and `unit` after it (`unit` may be empty): `"0.153 J"`,
/// `"1.2e17 J"` from 10⁶ up, `"∞ J"`, `"−∞ J"`, `"NaN J"`. At most 12 characters before the
/// unit for any `f64` and `decimals <= 3`.
pub fn figure(value: f64, decimals: usize, unit: &str) -> String {
    let number = if value.is_nan() {
        "NaN".to_string()
    } else if value.is_infinite() {
        if value > 0.0 { "∞" } else { "−∞" }.to_string()
    } else if value.abs() >= SCIENTIFIC_FROM {
        format!("{value:.1e}")
    } else {
        format!("{value:.decimals$}")
    };
    if unit.is_empty() {
        number
    } else {
        format!("{number} {unit}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordinary_values_keep_their_decimals() {
        assert_eq!(figure(0.15349, 3, "J"), "0.153 J");
        assert_eq!(figure(-2.5, 1, "mm"), "-2.5 mm");
        assert_eq!(figure(999_999.0, 0, ""), "999999");
        assert_eq!(figure(13.8, 2, "s"), "13.80 s");
    }

    #[test]
    fn huge_and_non_finite_values_stay_short() {
        assert_eq!(figure(1.2e17, 3, "J"), "1.2e17 J");
        assert_eq!(figure(-3.0e300, 3, "J"), "-3.0e300 J");
        assert_eq!(figure(f64::INFINITY, 3, "J"), "∞ J");
        assert_eq!(figure(f64::NEG_INFINITY, 3, "J"), "−∞ J");
        assert_eq!(figure(f64::NAN, 3, "J"), "NaN J");
        for v in [f64::MAX, f64::MIN, 1e300, -1e-300, f64::MIN_POSITIVE, 5e5] {
            let s = figure(v, 3, "");
            assert!(s.chars().count() <= 12, "{v}: {s}");
        }
    }
}
