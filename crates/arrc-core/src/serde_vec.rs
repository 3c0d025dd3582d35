//! Serde form of the `SVector<T, N>` parameters (θmin, θmax, θ̂(0), Γ): a flat list of `N`
//! numbers, `[-2.0, -2.0, -2.0, 0.0]`.
//!
//! nalgebra's own impl writes the same list but refuses a wrong length with "expected a matrix
//! array"; this one says how many numbers it wants: `invalid length 3, expected a list of 4
//! numbers`. No allocation: the elements go straight into the vector.

use core::fmt;
use core::marker::PhantomData;

use nalgebra::SVector;
use serde::de::{Error, IgnoredAny, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::real::Real;

/// Writes `v` as a list of its `N` components.
pub fn serialize<T, S, const N: usize>(v: &SVector<T, N>, serializer: S) -> Result<S::Ok, S::Error>
where
    T: Real + Serialize,
    S: Serializer,
{
    let mut t = serializer.serialize_tuple(N)?;
    for x in v.as_slice() {
        t.serialize_element(x)?;
    }
    t.end()
}

/// Reads a list of exactly `N` numbers.
pub fn deserialize<'de, T, D, const N: usize>(deserializer: D) -> Result<SVector<T, N>, D::Error>
where
    T: Real + Deserialize<'de>,
    D: Deserializer<'de>,
{
    deserializer.deserialize_seq(ListOf::<T, N>(PhantomData))
}

struct ListOf<T, const N: usize>(PhantomData<T>);

impl<'de, T: Real + Deserialize<'de>, const N: usize> Visitor<'de> for ListOf<T, N> {
    type Value = SVector<T, N>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a list of {N} numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut out = SVector::<T, N>::zeros();
        let mut len = 0usize;
        for slot in out.as_mut_slice() {
            match seq.next_element::<T>()? {
                Some(x) => *slot = x,
                None => return Err(A::Error::invalid_length(len, &self)),
            }
            len += 1;
        }
        // Count the surplus so that the message gives the length the user wrote.
        let mut extra = 0usize;
        while seq.next_element::<IgnoredAny>()?.is_some() {
            extra += 1;
        }
        if extra > 0 {
            return Err(A::Error::invalid_length(len.saturating_add(extra), &self));
        }
        Ok(out)
    }
}
