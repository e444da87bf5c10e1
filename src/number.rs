//! A number as a user reads it. The rule for every number in a message or
//! a text report:
//!
//! * a value the user gave prints as written: Rust's shortest round-trip
//!   form (`{:?}`: `0.1`, `1e300`), or [`Num`] in a report's columns;
//! * a value the tool derived prints to the digits that mean something,
//!   [`Sig`]: six significant digits, trailing zeros dropped, so that
//!   `9.809999999999997e-9` reads `9.81e-9` and `1.7000000000000002` reads
//!   `1.7`;
//! * a limit that a value is compared against prints in full beside it, as
//!   the value does (`apex 0.9446062207327381 m at or below the touchdown
//!   height 0.9446062207326681 m`): rounded, the two could read the same;
//! * either way the huge and the tiny are in exponent form, so that `1e300`
//!   prints as `1e300`, not as 301 digits.
//!
//! Files (CSV, JSON, exports) keep every digit: they are read back.

use core::fmt;

/// `x` with `{}`/`{:.p}` digits when `|x|` is in `[1e-4, 1e9)` (or zero or
/// not finite), with `{:e}`/`{:.pe}` outside; width and alignment are
/// honoured (right-aligned by default).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        let plain = x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&x.abs());
        let s = match (plain, f.precision()) {
            (true, None) => format!("{x}"),
            (true, Some(p)) => format!("{x:.p$}"),
            (false, None) => format!("{x:e}"),
            (false, Some(p)) => format!("{x:.p$e}"),
        };
        match (f.width(), f.align()) {
            (Some(w), Some(fmt::Alignment::Left)) => write!(f, "{s:<w$}"),
            (Some(w), Some(fmt::Alignment::Center)) => write!(f, "{s:^w$}"),
            (Some(w), _) => write!(f, "{s:>w$}"),
            (None, _) => f.write_str(&s),
        }
    }
}

/// A derived number to six significant digits, trailing zeros dropped:
/// plain when its decimal exponent is in `[-4, 6)`, exponent form outside
/// (`0.000123457`, `24.525`, `123457`, `1.23457e6`, `9.81e-9`); zero and
/// non-finite values as `{}` prints them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sig(pub f64);

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() {
            return write!(f, "{x}");
        }
        // Rounding to six digits first fixes the exponent (9.999996 → 1e1).
        let rounded = format!("{x:.5e}");
        let (mantissa, exponent) = rounded.split_once('e').unwrap_or((&rounded, "0"));
        let exponent: i32 = exponent.parse().unwrap_or(0);
        let trim = |s: &str| -> String {
            if s.contains('.') {
                s.trim_end_matches('0').trim_end_matches('.').to_owned()
            } else {
                s.to_owned()
            }
        };
        if (-4..6).contains(&exponent) {
            let decimals = (5 - exponent).max(0) as usize;
            let value: f64 = rounded.parse().unwrap_or(x);
            f.write_str(&trim(&format!("{value:.decimals$}")))
        } else {
            write!(f, "{}e{exponent}", trim(mantissa))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Num, Sig};

    #[test]
    fn derived_numbers_to_six_significant_digits() {
        assert_eq!(Sig(9.809999999999997e-9).to_string(), "9.81e-9");
        assert_eq!(Sig(1.7000000000000002).to_string(), "1.7");
        assert_eq!(Sig(-1.1500000000000001).to_string(), "-1.15");
        assert_eq!(Sig(24.525000000000002).to_string(), "24.525");
        assert_eq!(Sig(0.000123456789).to_string(), "0.000123457");
        assert_eq!(Sig(0.0000123456789).to_string(), "1.23457e-5");
        assert_eq!(Sig(123456.789).to_string(), "123457");
        assert_eq!(Sig(1234567.89).to_string(), "1.23457e6");
        assert_eq!(Sig(9.9999996).to_string(), "10");
        assert_eq!(Sig(999999.7).to_string(), "1e6");
        assert_eq!(Sig(1e300).to_string(), "1e300");
        assert_eq!(Sig(0.0).to_string(), "0");
        assert_eq!(Sig(f64::NAN).to_string(), "NaN");
    }

    #[test]
    fn everyday_numbers_plain_extremes_in_exponent_form() {
        assert_eq!(format!("{}", Num(0.165)), "0.165");
        assert_eq!(format!("{:.4}", Num(22.0)), "22.0000");
        assert_eq!(format!("{}", Num(1e300)), "1e300");
        assert_eq!(format!("{}", Num(-1e-300)), "-1e-300");
        assert_eq!(format!("{:.3}", Num(1e300)), "1.000e300");
        assert_eq!(format!("{:>8.2}", Num(1.5)), "    1.50");
        assert_eq!(format!("{:<6}", Num(0.0)), "0     ");
        assert_eq!(format!("{}", Num(f64::INFINITY)), "inf");
        assert_eq!(format!("{}", Num(123456789.0)), "123456789");
        assert_eq!(format!("{}", Num(1e9)), "1e9");
    }
}
