//! The clap argument structs of every `braiin` command, one module per command group, and their
//! conversion into the option structs the library crates take.
//!
//! Each argument struct has the fields of its library option struct, with the flags, defaults and
//! help text on them; [`options_args!`] declares both the struct and its `From` conversion, and
//! [`value_enum!`] gives a library enum a command-line twin (the library crates do not depend on
//! clap).

pub mod experiment;
pub mod harness;
pub mod report;
pub mod simulate;
pub mod train;

/// A command-line value into its library value: the identity for plain values, a [`value_enum!`]
/// twin into the library's enum (also in a `Vec`), an argument group into its options.
pub trait Convert<T> {
    fn convert(self) -> T;
}

impl<T> Convert<T> for T {
    fn convert(self) -> T {
        self
    }
}

/// Declares a clap argument struct (`#[derive(clap::Args)]`) and `From<it>` for the library's option
/// struct with the same fields, each converted with [`Convert`].
macro_rules! options_args {
    (
        $(#[$meta:meta])*
        pub struct $name:ident => $target:path {
            $( $(#[$field_meta:meta])* pub $field:ident : $ty:ty, )*
        }
    ) => {
        $(#[$meta])*
        #[derive(clap::Args, Debug, Clone)]
        pub struct $name {
            $( $(#[$field_meta])* pub $field: $ty, )*
        }

        impl From<$name> for $target {
            fn from(args: $name) -> Self {
                Self {
                    $( $field: $crate::args::Convert::convert(args.$field), )*
                }
            }
        }

        impl $crate::args::Convert<$target> for $name {
            fn convert(self) -> $target {
                self.into()
            }
        }
    };
}

/// Declares a clap value enum (`#[derive(clap::ValueEnum)]`) with the variants of a library enum,
/// `ALL` (its variants in order) and its conversion into the library's enum.
macro_rules! value_enum {
    (
        $(#[$meta:meta])*
        pub enum $name:ident => $target:ty {
            $( $(#[$variant_meta:meta])* $variant:ident, )*
        }
    ) => {
        $(#[$meta])*
        #[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $name {
            $( $(#[$variant_meta])* $variant, )*
        }

        impl $name {
            #[allow(dead_code)]
            pub const ALL: &'static [$name] = &[$($name::$variant),*];
        }

        impl From<$name> for $target {
            fn from(value: $name) -> Self {
                match value {
                    $( $name::$variant => <$target>::$variant, )*
                }
            }
        }

        impl $crate::args::Convert<$target> for $name {
            fn convert(self) -> $target {
                self.into()
            }
        }

        impl $crate::args::Convert<Vec<$target>> for Vec<$name> {
            fn convert(self) -> Vec<$target> {
                self.into_iter().map(Into::into).collect()
            }
        }
    };
}

pub(crate) use options_args;
pub(crate) use value_enum;

#[cfg(test)]
mod tests;
