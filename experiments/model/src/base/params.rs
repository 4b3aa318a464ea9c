//! Parameters declared once: [`params!`](crate::params) turns one
//! declaration per field — its doc, type, default and range — into the
//! struct (with the manifest's serde conventions: kebab-case keys,
//! unknown keys refused, missing keys defaulted, so the field is also its
//! line in the resolved manifest), its `Default` and its range `check`.
//! The checks run in the order the fields are declared; a struct's own
//! checks across fields follow in a `check` block, which may name more
//! arguments of `check` (`check(p, c, searches: &Searches)`: what a field
//! is checked against).
//!
//! ```
//! model::params! {
//!     /// `[example]`: the declaration is the documentation.
//!     pub struct ExampleParams {
//!         /// Random states tried.
//!         states: u64 = 400, count(1, 10_000_000);
//!         /// Seconds per slice.
//!         dt_s: f64 = 0.04, real(1e-4, 1.0);
//!         /// Not range-checked: any value of the type is valid.
//!         name: String = "thesis".to_owned();
//!     }
//!     check(p, c) {
//!         c.custom("name", !p.name.is_empty(), "must not be empty");
//!     }
//! }
//! let p = ExampleParams::default();
//! assert_eq!((p.states, p.dt_s), (400, 0.04));
//! let mut c = model::base::check::Checker::default();
//! ExampleParams { states: 0, ..p }.check(&mut c);
//! assert_eq!(c.into_errors()[0].path, "states");
//! ```
//!
//! Range kinds: `count(lo, hi)` and `real(lo, hi)` ([`Checker::count`],
//! [`Checker::real`]), `interval(min, max)` ([`Checker::interval`]),
//! `section` (a nested parameter struct, checked under the field's name
//! with [`Checker::nested`]); no kind, no check.
//!
//! [`Checker::count`]: super::check::Checker::count
//! [`Checker::real`]: super::check::Checker::real
//! [`Checker::interval`]: super::check::Checker::interval
//! [`Checker::nested`]: super::check::Checker::nested

/// Declares a parameter struct once; see [`base::params`](crate::base::params).
#[macro_export]
macro_rules! params {
    (
        $(#[$attr:meta])*
        pub struct $name:ident {
            $(
                $(#[$fattr:meta])*
                $field:ident : $ty:ty = $default:expr $(, $kind:ident $(($($arg:expr),* $(,)?))?)? ;
            )*
        }
        $(check($p:ident, $c:ident $(, $carg:ident: $cargty:ty)* $(,)?) $extra:block)?
    ) => {
        $(#[$attr])*
        #[derive(Debug, Clone, PartialEq, ::serde::Serialize, ::serde::Deserialize)]
        #[serde(deny_unknown_fields, rename_all = "kebab-case", default)]
        pub struct $name {
            $(
                $(#[$fattr])*
                pub $field: $ty,
            )*
        }

        impl ::core::default::Default for $name {
            fn default() -> Self {
                $name {
                    $($field: $default,)*
                }
            }
        }

        impl $name {
            /// Range checks of every field, in declaration order, under
            /// the checker's current section.
            #[allow(unused_variables)]
            pub fn check(
                &self,
                checker: &mut $crate::base::check::Checker,
                $($($carg: $cargty,)*)?
            ) {
                $(
                    $crate::params!(@check checker, self, $field $(, $kind $(($($arg),*))?)?);
                )*
                $({
                    let $p = self;
                    let $c = checker;
                    $extra
                })?
            }
        }
    };
    (@check $c:ident, $s:ident, $field:ident) => {};
    (@check $c:ident, $s:ident, $field:ident, count($lo:expr, $hi:expr)) => {
        $c.count(&$crate::params!(@key $field), $s.$field, $lo, $hi)
    };
    (@check $c:ident, $s:ident, $field:ident, real($lo:expr, $hi:expr)) => {
        $c.real(&$crate::params!(@key $field), $s.$field, $lo, $hi)
    };
    (@check $c:ident, $s:ident, $field:ident, interval($lo:expr, $hi:expr)) => {
        $c.interval(&$crate::params!(@key $field), $s.$field, $lo, $hi)
    };
    (@check $c:ident, $s:ident, $field:ident, section) => {
        $c.nested(&$crate::params!(@key $field), |c| $s.$field.check(c))
    };
    (@key $field:ident) => {
        ::core::stringify!($field).replace('_', "-")
    };
}
