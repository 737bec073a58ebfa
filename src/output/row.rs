//! Flat records: a struct of scalar fields that is at once a JSON object (serde), a row of a
//! table and the table's header. `record!` declares such a struct and derives
//! its column list from the field list, so a column is added in exactly one place.
//!
//! Every field's type implements [`Field`]: it names the column's [`Kind`] (for typed formats
//! such as Parquet) and gives the field's [`Cell`]. Numbers that are not finite are an empty
//! cell, and `null` in JSON (serde_json writes non-finite floats as `null`; [`Field::de`]
//! reads `null` back as NaN).

use serde::{Deserialize, Deserializer};

/// The type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `f64`; missing values are NaN / null.
    Float,
    /// A count (`u64`).
    Int,
    /// Text (an enum's name, a message).
    Text,
}

/// One column of a record: its name (the field's, and the JSON key) and its type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    pub name: &'static str,
    pub kind: Kind,
}

/// One value of a record.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell<'a> {
    /// A finite number, or `None` (not finite, or absent).
    Float(Option<f64>),
    Int(Option<u64>),
    Text(Option<&'a str>),
}

impl Cell<'_> {
    /// The cell as CSV text (unquoted): numbers round-trip, absent values are empty.
    pub fn text(&self) -> String {
        match self {
            Cell::Float(Some(v)) => v.to_string(),
            Cell::Int(Some(v)) => v.to_string(),
            Cell::Text(Some(s)) => (*s).to_owned(),
            Cell::Float(None) | Cell::Int(None) | Cell::Text(None) => String::new(),
        }
    }
}

/// A type that can be a column of a record.
pub trait Field: Sized {
    /// The column's type.
    const KIND: Kind;
    /// The value as a cell.
    fn cell(&self) -> Cell<'_>;
    /// Reads the value from JSON; `null` is accepted where the type has a missing value.
    fn de<'de, D: Deserializer<'de>>(d: D) -> Result<Self, D::Error>;
}

impl Field for f64 {
    const KIND: Kind = Kind::Float;
    fn cell(&self) -> Cell<'_> {
        Cell::Float(self.is_finite().then_some(*self))
    }
    fn de<'de, D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

impl Field for Option<f64> {
    const KIND: Kind = Kind::Float;
    fn cell(&self) -> Cell<'_> {
        Cell::Float(self.filter(|v| v.is_finite()))
    }
    fn de<'de, D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Option::<f64>::deserialize(d)
    }
}

impl Field for u64 {
    const KIND: Kind = Kind::Int;
    fn cell(&self) -> Cell<'_> {
        Cell::Int(Some(*self))
    }
    fn de<'de, D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        u64::deserialize(d)
    }
}

impl Field for Option<String> {
    const KIND: Kind = Kind::Text;
    fn cell(&self) -> Cell<'_> {
        Cell::Text(self.as_deref())
    }
    fn de<'de, D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Option::<String>::deserialize(d)
    }
}

/// Reads any [`Field`] from JSON (the `deserialize_with` of every field of a record).
pub fn de_field<'de, D: Deserializer<'de>, T: Field>(d: D) -> Result<T, D::Error> {
    T::de(d)
}

/// Declares a flat record struct (serde `Serialize` + `Deserialize`, every field through
/// [`Field`]) with `COLUMNS`, its column list in field order, and `cells()`, its values in the
/// same order. Field attributes (doc comments) pass through.
macro_rules! record {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $( $(#[$fmeta:meta])* pub $field:ident : $ty:ty, )*
        }
    ) => {
        $(#[$meta])*
        #[derive(serde::Serialize, serde::Deserialize)]
        pub struct $name {
            $(
                $(#[$fmeta])*
                #[serde(deserialize_with = "crate::output::row::de_field")]
                pub $field: $ty,
            )*
        }

        impl $name {
            /// The columns, in field order (the names are the JSON keys).
            pub const COLUMNS: &'static [crate::output::row::Column] = &[
                $( crate::output::row::Column {
                    name: stringify!($field),
                    kind: <$ty as crate::output::row::Field>::KIND,
                }, )*
            ];

            /// The values, in [`COLUMNS`](Self::COLUMNS) order.
            pub fn cells(&self) -> Vec<crate::output::row::Cell<'_>> {
                vec![ $( crate::output::row::Field::cell(&self.$field), )* ]
            }
        }
    };
}
pub(crate) use record;
