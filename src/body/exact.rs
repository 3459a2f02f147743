//! Fixed-length arrays of the body file read strictly: the TOML reader hands a `[f64; 3]` the
//! first three items of a longer array and drops the rest (`axis = [0, 1, 0, 7, "junk"]` was
//! read as `[0, 1, 0]`), so every vector field is read here, counting every item, and an array
//! of another length is refused with the field and the length found (toml adds the file's line
//! and column).

use serde::de::{self, Deserialize, Deserializer, IgnoredAny, SeqAccess, Visitor};
use std::fmt;
use std::marker::PhantomData;

/// `N` items of `T` from an array of exactly `N`; `field` and `what` (the items, e.g. "numbers
/// [x, y, z]") name it in the message.
pub(crate) fn array<'de, D, T, const N: usize>(
    d: D,
    field: &'static str,
    what: &'static str,
) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    struct Exact<T, const N: usize> {
        field: &'static str,
        what: &'static str,
        item: PhantomData<T>,
    }
    impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for Exact<T, N> {
        type Value = [T; N];
        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            write!(f, "`{}`: an array of {N} {}", self.field, self.what)
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
            let mut items: Vec<T> = Vec::with_capacity(N);
            while items.len() < N {
                match seq.next_element::<T>()? {
                    Some(x) => items.push(x),
                    None => break,
                }
            }
            // Count the rest whatever it holds: the length is what is wrong.
            let mut found = items.len();
            while seq.next_element::<IgnoredAny>()?.is_some() {
                found += 1;
            }
            if found != N {
                return Err(de::Error::custom(format!(
                    "`{}` takes {N} {}, not {found} (an array of length {found})",
                    self.field, self.what
                )));
            }
            items
                .try_into()
                .map_err(|_| de::Error::custom("unreachable: the length is checked"))
        }
    }
    d.deserialize_seq(Exact::<T, N> {
        field,
        what,
        item: PhantomData,
    })
}

/// Deserialize functions for `#[serde(deserialize_with)]`, one per field name.
macro_rules! exact_fields {
    ($($name:ident: [$t:ty; $n:literal] = $field:literal, $what:literal;)*) => {$(
        pub(crate) fn $name<'de, D: Deserializer<'de>>(d: D) -> Result<[$t; $n], D::Error> {
            array::<D, $t, $n>(d, $field, $what)
        }
    )*};
}

/// The same, for an optional field (absent: `None`).
macro_rules! exact_options {
    ($($name:ident: [$t:ty; $n:literal] = $field:literal, $what:literal;)*) => {$(
        pub(crate) fn $name<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[$t; $n]>, D::Error> {
            array::<D, $t, $n>(d, $field, $what).map(Some)
        }
    )*};
}

exact_fields! {
    half_extents: [f64; 3] = "half_extents", "numbers [x, y, z]";
    axis: [f64; 3] = "axis", "numbers [x, y, z]";
    center: [f64; 3] = "center", "numbers [x, y, z]";
    inertia: [f64; 6] = "inertia", "numbers [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]";
    offset: [f64; 3] = "offset", "numbers [x, y, z]";
    direction: [f64; 3] = "direction", "numbers [x, y, z]";
    position: [f64; 3] = "position", "numbers [x, y, z]";
    anchor: [f64; 3] = "anchor", "numbers [x, y, z]";
    rotation: [super::Profile; 3] = "rotation", "profiles [θx, θy, θz]";
}

exact_options! {
    f: [super::Profile; 3] = "f", "profiles [f1, f2, f3]";
    unit: [f64; 3] = "unit", "numbers [x, y, z]";
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_items_are_counted() {
        #[derive(serde::Deserialize, Debug)]
        struct V {
            #[serde(deserialize_with = "super::axis")]
            axis: [f64; 3],
        }
        let ok: V = toml::from_str("axis = [0, 1, 0]").unwrap();
        assert_eq!(ok.axis, [0.0, 1.0, 0.0]);
        for (text, found) in [
            ("axis = [0, 1, 0, 7, \"junk\"]", "not 5"),
            ("axis = [0, 1]", "not 2"),
            ("axis = []", "not 0"),
        ] {
            let e = toml::from_str::<V>(text).unwrap_err().to_string();
            assert!(
                e.contains("`axis` takes 3 numbers") && e.contains(found),
                "{e}"
            );
        }
    }
}
