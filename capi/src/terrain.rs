//! The shipped terrains (`surfaces/*.surf`, compiled into the `tumbleweed-surfaces` crate) as one type
//! in either precision, chosen by name at run time.

use tumbleweed_runtime::nalgebra::{RealField, Vector3};
use tumbleweed_runtime::{Surface, SurfaceEval};
use tumbleweed_surfaces::{Bowl, Crater, CraterField, Dunes, Incline, Mesa, Plane, WaveField};

macro_rules! terrains {
    ($($key:literal => $variant:ident),* $(,)?) => {
        /// One of the shipped terrains with its default parameters.
        #[derive(Clone, Copy, Debug)]
        pub enum Terrain<T> {
            $(#[doc = concat!("`", $key, "`")] $variant($variant<T>),)*
        }

        impl<T: RealField + Copy> Terrain<T> {
            /// The names, as scenarios and the command line spell them.
            pub const NAMES: &'static [&'static str] = &[$($key),*];

            /// The terrain called `name`.
            pub fn named(name: &str) -> Option<Self> {
                match name {
                    $($key => Some(Terrain::$variant($variant::default())),)*
                    _ => None,
                }
            }
        }

        impl<T: RealField + Copy> Surface<T> for Terrain<T> {
            // A height field when every terrain is one (all shipped terrains are): the
            // right-hand side then takes the same form as for the terrain's own type.
            const HEIGHT_FIELD: bool = $(<$variant<T> as Surface<T>>::HEIGHT_FIELD &&)* true;

            #[inline]
            fn eval(&self, p: &Vector3<T>) -> SurfaceEval<T> {
                match self {
                    $(Terrain::$variant(s) => s.eval(p),)*
                }
            }
            #[inline]
            fn value(&self, p: &Vector3<T>) -> T {
                match self {
                    $(Terrain::$variant(s) => s.value(p),)*
                }
            }
        }
    };
}

terrains! {
    "bowl" => Bowl,
    "crater" => Crater,
    "craterfield" => CraterField,
    "dunes" => Dunes,
    "incline" => Incline,
    "mesa" => Mesa,
    "plane" => Plane,
    "wavefield" => WaveField,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every shipped terrain is here (the list follows `BUILTIN_SURFACES`).
    #[test]
    fn every_shipped_terrain_is_named() {
        let shipped: Vec<&str> = tumbleweed_surfaces::BUILTIN_SURFACES
            .iter()
            .map(|s| s.key)
            .collect();
        assert_eq!(Terrain::<f64>::NAMES, shipped.as_slice());
        assert!(Terrain::<f32>::named("crater").is_some());
        assert!(Terrain::<f64>::named("moon").is_none());
    }
}
