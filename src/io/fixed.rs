//! Fixed-length lists of the file formats: a position is `[x, y, z]`, a
//! plane `[A, B, C, D]`, a probe point `[u, v]`.
//!
//! Every fixed-length list of a scene or lesson file is read through one
//! type, [`Fixed`], so that a list with too many values is refused exactly
//! like one with too few: with the same message, at a place in the file and
//! with a hint that says what the list holds. (A plain Rust array `[T; 3]`
//! would read the first three values and silently drop the rest, so that
//! `eye = [0, 1.5, 5, nan]` loaded as `[0, 1.5, 5]`.)
//!
//! * Too few values: the error points at the list, `invalid length 2,
//!   expected an array of length 3 (a position)`.
//! * Too many: the error points at the **first extra value**, `invalid
//!   length 4, expected an array of length 3 (a position); the extra values
//!   start here`, whatever that value is (a number, a word, a list).
//!
//! The hint comes from [`hint_for_length`]: "a position has 3 numbers: x,
//! y, z, e.g. [0.0, 1.0, 0.0]".

use serde::Deserialize;
use serde::de::{self, DeserializeSeed, Deserializer, SeqAccess, Visitor};
use std::fmt;
use std::marker::PhantomData;
use std::ops::Deref;

/// What a kind of list holds, for messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ListKind {
    /// Named in the message: "a position".
    pub noun: &'static str,
    /// The hint: what the values are, with an example.
    pub hint: &'static str,
}

/// A kind of fixed-length list (a marker type for [`Fixed`]).
pub trait Kind {
    /// What the list holds.
    const KIND: ListKind;
}

macro_rules! kinds {
    ($($(#[$doc:meta])* $name:ident: $noun:literal, $hint:literal;)*) => {
        $(
            $(#[$doc])*
            #[derive(Debug)]
            pub struct $name;
            impl Kind for $name {
                const KIND: ListKind = ListKind { noun: $noun, hint: $hint };
            }
        )*
        /// Every kind of list, for [`hint_for_length`].
        pub const KINDS: &[ListKind] = &[$(<$name as Kind>::KIND),*];
    };
}

kinds! {
    /// `[x, y, z]`: eye, target, centres, light positions, vertices, corners.
    Position: "a position", "a position has 3 numbers: x, y, z, e.g. [0.0, 1.0, 0.0]";
    /// `[x, y, z]`: up, a directional light's direction.
    Direction: "a direction", "a direction has 3 numbers: x, y, z, e.g. [0.0, -1.0, 0.0]";
    /// `[r, g, b]`: colours have no alpha.
    Colour: "a colour",
        "a colour has 3 numbers: r, g, b, each from 0 (none) to 1 (full); there is no alpha, so write an RGBA colour [r, g, b, a] as [r, g, b]";
    /// `[kc, kl, kq]`.
    Attenuation: "attenuation",
        "attenuation has 3 numbers: kc, kl, kq of the factor 1 / (kc + kl d + kq d^2), e.g. [1.0, 0.09, 0.032]";
    /// `[A, B, C, D]`.
    PlaneCoefficients: "plane coefficients",
        "plane coefficients are 4 numbers: A, B, C, D of the plane Ax + By + Cz + D = 0, e.g. [0.0, 1.0, 0.0, 0.0] for the floor y = 0";
    /// `[[x_min, y_min, z_min], [x_max, y_max, z_max]]`.
    Bounds: "bounds",
        "bounds are 2 corners of 3 numbers each: [[x_min, y_min, z_min], [x_max, y_max, z_max]]";
    /// `[i, j, k]`: vertex indices of a mesh triangle.
    Triangle: "a triangle",
        "a triangle has 3 vertex indices, e.g. [0, 1, 2]; split a quad [0, 1, 2, 3] into two triangles [0, 1, 2] and [0, 2, 3]";
    /// `[u, v]`: quads of a parametric surface.
    Resolution: "a resolution",
        "resolution has 2 whole numbers: the quads along u and along v, e.g. [48, 24]";
    /// `[min, max]`: a parametric surface's u or v.
    Range: "a parameter range", "a parameter range has 2 numbers: [min, max], e.g. [0.0, 6.283185]";
    /// `[u, v]`: a lesson step's probe point.
    Probe: "a probe point",
        "probe has 2 numbers: [u, v], the fractions of the image width and height, each in [0, 1], e.g. [0.5, 0.5]";
}

/// A list of exactly `N` values of kind `K`; reads like `[T; N]`.
pub struct Fixed<T, const N: usize, K>([T; N], PhantomData<K>);

impl<T, const N: usize, K> Deref for Fixed<T, N, K> {
    type Target = [T; N];
    fn deref(&self) -> &[T; N] {
        &self.0
    }
}

impl<T: fmt::Debug, const N: usize, K> fmt::Debug for Fixed<T, N, K> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

/// The message for a list of `found` values (`None`: more than `n`, how
/// many is unknown) where `n` are needed.
#[must_use]
pub fn length_message(found: Option<usize>, n: usize, kind: &ListKind) -> String {
    let noun = kind.noun;
    match found {
        Some(f) if f < n => {
            format!("invalid length {f}, expected an array of length {n} ({noun})")
        }
        Some(f) => format!(
            "invalid length {f}, expected an array of length {n} ({noun}); the extra values start here"
        ),
        None => format!(
            "invalid length: more than {n} values, expected an array of length {n} ({noun}); the extra values start here"
        ),
    }
}

/// The hint for a message made by [`length_message`] (`None` for any other).
#[must_use]
pub fn hint_for_length(message: &str) -> Option<&'static str> {
    if !message.starts_with("invalid length") {
        return None;
    }
    KINDS
        .iter()
        .find(|k| message.contains(&format!(" ({})", k.noun)))
        .map(|k| k.hint)
}

impl<'de, T: Deserialize<'de>, const N: usize, K: Kind> Deserialize<'de> for Fixed<T, N, K> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_seq(ListVisitor::<T, N, K>(PhantomData))
    }
}

struct ListVisitor<T, const N: usize, K>(PhantomData<(T, K)>);

impl<'de, T: Deserialize<'de>, const N: usize, K: Kind> Visitor<'de> for ListVisitor<T, N, K> {
    type Value = Fixed<T, N, K>;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "an array of length {N} ({})", K::KIND.noun)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        // The TOML reader knows how many values the list has.
        let total = seq.size_hint();
        let mut items = Vec::with_capacity(N);
        while items.len() < N {
            match seq.next_element::<T>()? {
                Some(x) => items.push(x),
                None => {
                    return Err(de::Error::custom(length_message(
                        Some(items.len()),
                        N,
                        &K::KIND,
                    )));
                }
            }
        }
        // A value after the N-th is refused while it is being read, so the
        // reader attaches *its* place in the file to the error.
        let refuse = Refuse(length_message(total.filter(|&t| t > N), N, &K::KIND));
        seq.next_element_seed(refuse)?;
        let items: [T; N] = items
            .try_into()
            .map_err(|_| de::Error::custom(length_message(None, N, &K::KIND)))?;
        Ok(Fixed(items, PhantomData))
    }
}

/// Reads any value and refuses it with a message.
struct Refuse(String);

impl<'de> DeserializeSeed<'de> for Refuse {
    type Value = ();
    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

macro_rules! refuse {
    ($($method:ident: $t:ty),*) => {
        $(
            fn $method<E: de::Error>(self, _: $t) -> Result<(), E> {
                Err(E::custom(self.0))
            }
        )*
    };
}

impl<'de> Visitor<'de> for Refuse {
    type Value = ();
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
    refuse!(visit_bool: bool, visit_i64: i64, visit_u64: u64, visit_i128: i128,
        visit_u128: u128, visit_f64: f64, visit_str: &str);
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        Err(E::custom(self.0))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, _: A) -> Result<(), A::Error> {
        Err(de::Error::custom(self.0))
    }
    fn visit_map<A: de::MapAccess<'de>>(self, _: A) -> Result<(), A::Error> {
        Err(de::Error::custom(self.0))
    }
}
