//! Numbers checked while the model file is read, so that a bad value is reported at its own
//! line and column by the RON parser ("expected a positive number (N), got -2500").

use serde::{Deserialize, Deserializer};

macro_rules! checked_number {
    ($(#[$doc:meta])* $name:ident, $test:expr, $expected:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, PartialOrd, serde::Serialize)]
        #[serde(transparent)]
        pub struct $name(pub f64);

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let v = f64::deserialize(d)?;
                let ok: fn(f64) -> bool = $test;
                if ok(v) {
                    Ok($name(v))
                } else {
                    Err(serde::de::Error::custom(format!(concat!("expected ", $expected, ", got {}"), v)))
                }
            }
        }

        impl From<$name> for f64 {
            fn from(v: $name) -> f64 {
                v.0
            }
        }
    };
}

checked_number!(
    /// A finite number > 0.
    Positive,
    |v| v.is_finite() && v > 0.0,
    "a finite number greater than zero"
);
checked_number!(
    /// A finite number >= 0.
    NonNegative,
    |v| v.is_finite() && v >= 0.0,
    "a finite number not below zero"
);
checked_number!(
    /// A finite number.
    Finite,
    |v| v.is_finite(),
    "a finite number"
);
checked_number!(
    /// A number in [0, 1).
    Fraction,
    |v| v.is_finite() && (0.0..1.0).contains(&v),
    "a number from 0 up to (not including) 1"
);
