//! Quantities with units in case files: a plain number is SI (m or s); a string
//! carries a unit suffix: lengths `"2.5 mm"`, `"40 um"` (also `µm`), `"0.1 m"`;
//! times `"10 ms"`, `"5 us"` (also `µs`), `"1 s"`.

use std::fmt;

use serde::de::{self, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

fn parse_with_units(s: &str, units: &[(&str, f64)], what: &str) -> Result<f64, String> {
    let t = s.trim();
    let split = t.find(|c: char| c.is_alphabetic() || c == 'µ').unwrap_or(t.len());
    let (num, unit) = (t[..split].trim(), t[split..].trim());
    let value: f64 = num.parse().map_err(|_| format!("`{s}` is not a {what}: expected a number followed by a unit ({})", names(units)))?;
    if !value.is_finite() {
        return Err(format!("`{s}` is not finite"));
    }
    match units.iter().find(|(u, _)| *u == unit) {
        Some((_, f)) => Ok(value * f),
        None if unit.is_empty() => Err(format!("`{s}` has no unit; write e.g. `{num} {}` or a plain number in SI", units[0].0)),
        None => Err(format!("unknown {what} unit `{unit}` in `{s}` (accepted: {})", names(units))),
    }
}

fn names(units: &[(&str, f64)]) -> String {
    units.iter().map(|(u, _)| *u).collect::<Vec<_>>().join(", ")
}

const LENGTH_UNITS: &[(&str, f64)] = &[("m", 1.0), ("mm", 1e-3), ("um", 1e-6), ("µm", 1e-6)];
const TIME_UNITS: &[(&str, f64)] = &[("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("µs", 1e-6)];

macro_rules! quantity {
    ($name:ident, $units:expr, $what:expr, $doc:expr) => {
        #[doc = $doc]
        #[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize, Default)]
        #[serde(transparent)]
        pub struct $name(pub f64);

        impl $name {
            /// Parses a string with a unit suffix.
            pub fn parse(s: &str) -> Result<Self, String> {
                parse_with_units(s, $units, $what).map($name)
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct V;
                impl Visitor<'_> for V {
                    type Value = $name;
                    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                        write!(f, "a {} as a number in SI or a string with a unit ({})", $what, names($units))
                    }
                    fn visit_f64<E: de::Error>(self, v: f64) -> Result<$name, E> {
                        if v.is_finite() { Ok($name(v)) } else { Err(E::custom(format!("{} must be finite", $what))) }
                    }
                    fn visit_i64<E: de::Error>(self, v: i64) -> Result<$name, E> {
                        Ok($name(v as f64))
                    }
                    fn visit_u64<E: de::Error>(self, v: u64) -> Result<$name, E> {
                        Ok($name(v as f64))
                    }
                    fn visit_str<E: de::Error>(self, v: &str) -> Result<$name, E> {
                        $name::parse(v).map_err(E::custom)
                    }
                }
                d.deserialize_any(V)
            }
        }
    };
}

quantity!(Length, LENGTH_UNITS, "length", "A length in m (case files accept `m`, `mm`, `um`).");
quantity!(Duration, TIME_UNITS, "time", "A time in s (case files accept `s`, `ms`, `us`).");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suffixes_convert_to_si() {
        assert_eq!(Length::parse("2.5 mm").unwrap().0, 2.5e-3);
        assert!((Length::parse("40um").unwrap().0 - 40e-6).abs() < 1e-18);
        assert_eq!(Length::parse("0.1 m").unwrap().0, 0.1);
        assert_eq!(Duration::parse("10 ms").unwrap().0, 10e-3);
        assert!((Duration::parse("5 us").unwrap().0 - 5e-6).abs() < 1e-18);
        let e = Length::parse("3 inch").unwrap_err();
        assert!(e.contains("unknown length unit `inch`"), "{e}");
        assert!(Duration::parse("3").unwrap_err().contains("no unit"));
    }
}
