//! `--columns`: choosing the columns of a table, by name.
//!
//! Each table has a column enum implementing [`Column`]; the command
//! computes only what the chosen columns need.

use eca_core::spec::closest_key;

use crate::error::{Error, Result};

/// A column of a table.
///
/// Define a column enum with [`columns!`](crate::columns!): each variant
/// with its header name, written once, from which [`Column::ALL`] (in
/// declaration order) and [`Column::name`] follow.
pub trait Column: Copy + PartialEq + 'static {
    /// Every column, in default order.
    const ALL: &'static [Self];
    /// The header name (with units).
    fn name(self) -> &'static str;
}

/// Defines a column enum and its [`Column`] implementation from one list of
/// `Variant => "header_name"` pairs (attributes and doc comments allowed on
/// the enum and on each variant). `ALL` is the declaration order.
///
/// ```
/// eca_io::columns! {
///     /// The columns of a small table.
///     #[derive(Clone, Copy, Debug, PartialEq, Eq)]
///     pub enum Small {
///         /// The index.
///         Index => "index",
///         Depth => "z_mm",
///     }
/// }
/// use eca_io::columns::Column;
/// assert_eq!(Small::ALL, &[Small::Index, Small::Depth]);
/// assert_eq!(Small::Depth.name(), "z_mm");
/// ```
#[macro_export]
macro_rules! columns {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident {
            $( $(#[$vmeta:meta])* $variant:ident => $text:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis enum $name {
            $( $(#[$vmeta])* $variant ),+
        }

        impl $name {
            /// The column names, in the order of `ALL`.
            #[allow(dead_code)]
            pub const NAMES: &'static [&'static str] = &[ $( $text ),+ ];
        }

        impl $crate::columns::Column for $name {
            const ALL: &'static [$name] = &[ $( $name::$variant ),+ ];

            fn name(self) -> &'static str {
                match self {
                    $( $name::$variant => $text ),+
                }
            }
        }
    };
}

/// The columns named in `spec` (comma-separated), or all of them.
///
/// `extra` are names accepted besides `C::ALL` (and ignored here, e.g. the
/// varied key of a sweep, which always comes first). An unknown name is an
/// error listing the valid names and the closest one; a repeated name is an
/// error too.
pub fn select<C: Column>(
    spec: Option<&str>,
    command: &str,
    extra: &[&'static str],
) -> Result<Vec<C>> {
    let Some(spec) = spec else {
        return Ok(C::ALL.to_vec());
    };
    let mut chosen: Vec<C> = Vec::new();
    let mut seen: Vec<&str> = Vec::new();
    for name in spec.split(',').map(str::trim) {
        if name.is_empty() {
            return Err(Error::input(format!(
                "--columns {spec}: empty column name; allowed: {}",
                valid(C::ALL, extra).join(", ")
            )));
        }
        if seen.contains(&name) {
            return Err(Error::input(format!(
                "--columns {spec}: column `{name}` is given twice; allowed: each column once"
            )));
        }
        seen.push(name);
        if extra.contains(&name) {
            continue;
        }
        match C::ALL.iter().find(|c| c.name() == name) {
            Some(&c) => chosen.push(c),
            None => {
                let names = valid(C::ALL, extra);
                let hint = closest_key(name, &names)
                    .map(|s| format!(" (did you mean `{s}`?)"))
                    .unwrap_or_default();
                return Err(Error::input(format!(
                    "--columns: unknown column `{name}` for `eca {command}`{hint}; valid columns: {}",
                    names.join(", ")
                )));
            }
        }
    }
    Ok(chosen)
}

fn valid<C: Column>(all: &[C], extra: &[&'static str]) -> Vec<&'static str> {
    extra
        .iter()
        .copied()
        .chain(all.iter().map(|c| c.name()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Copy, Debug, PartialEq)]
    enum T {
        A,
        Bee,
    }
    impl Column for T {
        const ALL: &'static [T] = &[T::A, T::Bee];
        fn name(self) -> &'static str {
            match self {
                T::A => "a_mm",
                T::Bee => "bee_deg",
            }
        }
    }

    #[test]
    fn selection() {
        assert_eq!(select::<T>(None, "t", &[]).unwrap(), vec![T::A, T::Bee]);
        assert_eq!(
            select::<T>(Some("bee_deg, a_mm"), "t", &[]).unwrap(),
            vec![T::Bee, T::A]
        );
        let e = select::<T>(Some("be_deg"), "t", &[]).unwrap_err();
        assert_eq!(
            e.message(),
            "--columns: unknown column `be_deg` for `eca t` (did you mean `bee_deg`?); \
             valid columns: a_mm, bee_deg"
        );
        assert!(select::<T>(Some("a_mm,a_mm"), "t", &[]).is_err());
        assert!(select::<T>(Some(""), "t", &[]).is_err());
    }
}
