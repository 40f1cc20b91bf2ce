//! Fixed-length lists in input files. serde's own arrays read the first N values of a list and
//! drop the rest without a word; with these, a list of any other length is an error that names
//! the key and both lengths ("invalid length 4, expected a list of exactly 3 values").
//! Used as `#[serde(deserialize_with = "exact::array")]` (and its `option_`/`map_of_` forms,
//! with `#[serde(default)]` for an optional key).

use serde::de::{Deserialize, Deserializer, Error, IgnoredAny, SeqAccess, Visitor};
use std::collections::BTreeMap;
use std::fmt;
use std::marker::PhantomData;

/// A list of exactly `N` values.
struct Exact<T, const N: usize>([T; N]);

struct ExactVisitor<T, const N: usize>(PhantomData<T>);

impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for ExactVisitor<T, N> {
    type Value = Exact<T, N>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a list of exactly {N} values")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut items = Vec::with_capacity(N);
        while let Some(item) = seq.next_element::<T>()? {
            if items.len() == N {
                let mut len = N + 1;
                while seq.next_element::<IgnoredAny>()?.is_some() {
                    len += 1;
                }
                return Err(A::Error::invalid_length(len, &self));
            }
            items.push(item);
        }
        let len = items.len();
        items
            .try_into()
            .map(Exact)
            .map_err(|_| A::Error::invalid_length(len, &self))
    }
}

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Exact<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_seq(ExactVisitor::<T, N>(PhantomData))
    }
}

/// The list a visitor of a wider type has been handed, read as exactly `N` numbers.
pub fn from_seq<'de, A: SeqAccess<'de>, const N: usize>(seq: A) -> Result<[f64; N], A::Error> {
    ExactVisitor::<f64, N>(PhantomData)
        .visit_seq(seq)
        .map(|e| e.0)
}

pub fn array<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    Exact::<f64, N>::deserialize(d).map(|e| e.0)
}

pub fn option_array<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<[f64; N]>, D::Error> {
    Option::<Exact<f64, N>>::deserialize(d).map(|o| o.map(|e| e.0))
}

/// An `R`×`C` matrix as a list of `R` rows of `C` numbers.
pub fn option_matrix<'de, D: Deserializer<'de>, const R: usize, const C: usize>(
    d: D,
) -> Result<Option<[[f64; C]; R]>, D::Error> {
    Option::<Exact<Exact<f64, C>, R>>::deserialize(d).map(|o| o.map(|m| m.0.map(|row| row.0)))
}

pub fn map_of_arrays<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<BTreeMap<String, [f64; N]>, D::Error> {
    BTreeMap::<String, Exact<f64, N>>::deserialize(d)
        .map(|m| m.into_iter().map(|(k, v)| (k, v.0)).collect())
}
