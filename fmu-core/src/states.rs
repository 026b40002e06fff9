//! What each version's state machine declares itself with: the set of states
//! its masks are ([`state_set!`](crate::state_set)) and its list of functions
//! with their C names ([`function_list!`](crate::function_list)); the states
//! and functions differ per version, the declarations are the same.

/// Declares `pub struct States(u16)`, a set of the enum `$state`'s variants
/// (each one bit, `1 << n`), with `NONE`, `contains` and the `const fn of`
/// that builds the masks at compile time.
#[macro_export]
macro_rules! state_set {
    ($state:ident) => {
        /// A set of states.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct States(u16);

        impl States {
            pub const NONE: States = States(0);

            #[inline]
            pub const fn contains(self, s: $state) -> bool {
                self.0 & (s as u16) != 0
            }

            pub const fn of(states: &[$state]) -> States {
                let mut bits = 0;
                let mut i = 0;
                while i < states.len() {
                    bits |= states[i] as u16;
                    i += 1;
                }
                States(bits)
            }
        }
    };
}

/// Declares `pub enum Function` (the functions of a version that take an
/// instance), its C names (`name`) and the list of all of them (`ALL`), from
/// one list `Variant => "cName",`.
#[macro_export]
macro_rules! function_list {
    ($doc:literal, $($variant:ident => $name:literal,)*) => {
        #[doc = $doc]
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Function {
            $($variant,)*
        }

        impl Function {
            /// Every function, for tests that go through them all.
            pub const ALL: &'static [Function] = &[$(Function::$variant,)*];

            /// The C name, for messages.
            pub fn name(self) -> &'static str {
                match self {
                    $(Function::$variant => $name,)*
                }
            }
        }
    };
}
