//! The repairs' table, made by one macro ([`repairs!`], invoked once in
//! `repairs`): per repair its module, its kind, its `--repairs` name, the
//! label the trace shows, its place in the list's order, whether it is on
//! by default, the frame counters it adds to (fields of `PeelSummary`,
//! each with the words the summary prints) and how it is made. From it
//! come [`RepairKind`](super::RepairKind) and
//! [`RepairSet`](super::RepairSet), the names `--repairs` parses, the
//! order the list runs, the trace page's list and the summary's counters.
//! An entry without one of these does not compile, a counter that is not
//! a field of `PeelSummary` neither; the rest (distinct names, an order
//! that is a permutation) is tested in `repairs`.

/// The table (see the module doc). Each entry:
///
/// ```text
/// /// what moved the ray (the kind's doc)
/// Kind => module {
///     name: "--repairs name", label: "the trace's words",
///     order: N, default: true|false,
///     counters: [field: "the summary's words", …],
///     make: an expression of a `Box<dyn Repair>`,
/// }
/// ```
macro_rules! repairs {
    ($(
        $(#[$doc:meta])*
        $kind:ident => $module:ident {
            name: $name:literal,
            label: $label:literal,
            order: $order:literal,
            default: $default:literal,
            counters: [$($counter:ident: $words:literal),* $(,)?],
            make: $make:expr $(,)?
        }
    ),+ $(,)?) => {
        $(pub mod $module;)+

        /// Which repair moved a ray on (the trace's record: `RepairList::log`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum RepairKind {
            $($(#[$doc])* $kind,)+
        }

        impl RepairKind {
            /// Every repair, in the table's order (the order `--repairs`
            /// and the statistics list them; the list runs them in
            /// [`RepairKind::order`]).
            pub const ALL: &'static [RepairKind] = &[$(RepairKind::$kind),+];

            /// The name `render --repairs` knows it by.
            pub const fn name(self) -> &'static str {
                match self { $(RepairKind::$kind => $name,)+ }
            }

            /// What the trace says it did to a ray.
            pub const fn label(self) -> &'static str {
                match self { $(RepairKind::$kind => $label,)+ }
            }

            /// Its place in the list (`RepairList`: the stages run over the
            /// repairs in this order).
            pub const fn order(self) -> usize {
                match self { $(RepairKind::$kind => $order,)+ }
            }

            /// Whether `RepairSet::DEFAULT` has it.
            pub const fn on_by_default(self) -> bool {
                match self { $(RepairKind::$kind => $default,)+ }
            }

            /// The frame counters it adds to: the field's name, the
            /// summary's words for it, and its value in `summary`.
            pub fn counters(
                self,
                summary: &crate::frame::PeelSummary,
            ) -> Vec<(&'static str, &'static str, usize)> {
                match self {
                    $(RepairKind::$kind => vec![
                        $((stringify!($counter), $words, summary.$counter)),*
                    ],)+
                }
            }

            /// A new repair of this kind, for the list.
            fn make(self) -> Box<dyn Repair> {
                match self { $(RepairKind::$kind => $make,)+ }
            }
        }
    };
}
