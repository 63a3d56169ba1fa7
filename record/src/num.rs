//! Numbers in a recording's JSON. JSON has no NaN or infinity, so a non-finite value is
//! written as the string `"NaN"`, `"inf"` or `"-inf"` (what trajectory.csv writes for it):
//! never a number a plot would take for data, and read back exactly. Finite values are
//! written in the shortest form that parses back to the same `f64`.

use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize, Serializer};

/// An `f64` as a recording writes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let v = self.0;
        if v.is_finite() {
            s.serialize_f64(v)
        } else if v.is_nan() {
            s.serialize_str("NaN")
        } else if v > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }
}

struct NumVisitor;

impl Visitor<'_> for NumVisitor {
    type Value = Num;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a number, or \"NaN\", \"inf\" or \"-inf\"")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Num, E> {
        Ok(Num(v))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Num, E> {
        Ok(Num(v as f64))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Num, E> {
        Ok(Num(v as f64))
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<Num, E> {
        match v {
            "NaN" => Ok(Num(f64::NAN)),
            "inf" => Ok(Num(f64::INFINITY)),
            "-inf" => Ok(Num(f64::NEG_INFINITY)),
            _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
        }
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NumVisitor)
    }
}

/// The first `n` values of `v`, as written.
pub fn nums(v: &[f64], n: usize) -> Vec<Num> {
    v.iter().take(n).copied().map(Num).collect()
}

/// `v` read back into a fixed array (entries past its length are zero, as in the frames).
pub fn array<const N: usize>(v: &[Num]) -> [f64; N] {
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(v) {
        *o = x.0;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_values_are_strings_and_every_value_reads_back_exactly() {
        let values = [
            0.1,
            -1e-300,
            6.627450882752484e66,
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
        ];
        let text = serde_json::to_string(&nums(&values, values.len())).unwrap();
        assert_eq!(
            text,
            r#"[0.1,-1e-300,6.627450882752484e+66,"NaN","inf","-inf"]"#
        );
        let back: Vec<Num> = serde_json::from_str(&text).unwrap();
        for (a, b) in values.iter().zip(&back) {
            assert!(a.to_bits() == b.0.to_bits() || (a.is_nan() && b.0.is_nan()));
        }
        assert!(serde_json::from_str::<Num>("\"infinity\"").is_err());
    }
}
