//! Which repairs run ([`RepairSet`]): one bit per kind of the table
//! (`repairs!`), its sets (none, the default, all) made from the table, and
//! `render --repairs`'s names.

use super::RepairKind;
use crate::error::{Error, Result};

/// The repairs: what the peeling loop does, on top of Figure 6's rules, for
/// rays that the rules leave waiting forever on real grids. Each is one
/// module of `peel::repairs` and one entry of its table (`repairs!`: name,
/// switch, counters, trace label, order), whose doc names the failure it
/// repairs and the measurement that shows it (reference/stability.md).
/// [`RepairSet::NONE`] is the paper's method and nothing else (`render
/// --literal`); the default is every repair the table marks so (all but
/// `every-reentry`, which changes the paper's schedule). A set is one bit
/// per [`RepairKind`], its switch.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct RepairSet(u32);

/// The table's default set.
impl Default for RepairSet {
    fn default() -> Self {
        RepairSet::DEFAULT
    }
}

impl std::fmt::Debug for RepairSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_set().entries(self.names()).finish()
    }
}

impl RepairSet {
    /// The paper's rules and nothing else.
    pub const NONE: RepairSet = RepairSet(0);
    /// What a frame runs unless told otherwise (`RepairSet::default()`).
    pub const DEFAULT: RepairSet = RepairSet::of_table(true);
    pub const ALL: RepairSet = RepairSet::of_table(false);

    /// Every repair of the table (`defaults_only`: those on by default).
    const fn of_table(defaults_only: bool) -> RepairSet {
        let mut set = RepairSet::NONE;
        let mut i = 0;
        while i < RepairKind::ALL.len() {
            let kind = RepairKind::ALL[i];
            if !defaults_only || kind.on_by_default() {
                set = set.with(kind, true);
            }
            i += 1;
        }
        set
    }

    /// Whether repair `kind` is on.
    pub const fn contains(self, kind: RepairKind) -> bool {
        self.0 & (1 << kind as u32) != 0
    }

    /// This set with repair `kind` on or off.
    pub const fn with(self, kind: RepairKind, on: bool) -> RepairSet {
        match on {
            true => RepairSet(self.0 | 1 << kind as u32),
            false => RepairSet(self.0 & !(1 << kind as u32)),
        }
    }

    /// The repairs on, in the table's order.
    pub fn kinds(self) -> impl Iterator<Item = RepairKind> {
        RepairKind::ALL
            .iter()
            .copied()
            .filter(move |&k| self.contains(k))
    }

    /// Parses a list of repairs (`render --repairs`): `none`, `default`,
    /// `all`, or comma-separated names of [`RepairKind::ALL`].
    pub fn parse(s: &str) -> Result<RepairSet> {
        match s.trim() {
            "none" => return Ok(RepairSet::NONE),
            "default" => return Ok(RepairSet::default()),
            "all" => return Ok(RepairSet::ALL),
            _ => {}
        }
        let mut set = RepairSet::NONE;
        for name in s.split(',').map(str::trim) {
            match RepairKind::ALL.iter().find(|k| k.name() == name) {
                Some(&kind) => set = set.with(kind, true),
                None => {
                    let names: Vec<&str> = RepairKind::ALL.iter().map(|k| k.name()).collect();
                    return Err(Error::setting(
                        "repairs",
                        format!(
                            "none, default, all, or a comma-separated list of {}",
                            names.join(", ")
                        ),
                        format!("\"{s}\" (\"{name}\" is not a repair)"),
                    ));
                }
            }
        }
        Ok(set)
    }

    /// The names of the repairs on, in the table's order.
    pub fn names(&self) -> Vec<&'static str> {
        self.kinds().map(RepairKind::name).collect()
    }

    /// In words, for the statistics.
    pub fn describe(&self) -> String {
        if *self == RepairSet::NONE {
            "none (Figure 6's rules only)".to_string()
        } else {
            self.names().join(", ")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repair_sets_parse_and_print_back() {
        assert_eq!(RepairSet::parse("none").unwrap(), RepairSet::NONE);
        assert_eq!(RepairSet::parse("all").unwrap(), RepairSet::ALL);
        assert_eq!(RepairSet::parse("default").unwrap(), RepairSet::default());
        assert!(!RepairSet::default().contains(RepairKind::EveryReentry));
        let some = RepairSet::parse("edge-ties, watchdog").unwrap();
        assert_eq!(some.names(), ["edge-ties", "watchdog"]);
        assert_eq!(RepairSet::parse(&some.names().join(",")).unwrap(), some);
        for set in [RepairSet::ALL, RepairSet::default()] {
            assert_eq!(RepairSet::parse(&set.names().join(",")).unwrap(), set);
        }
        assert_eq!(RepairSet::NONE.describe(), "none (Figure 6's rules only)");
        assert_eq!(format!("{some:?}"), r#"{"edge-ties", "watchdog"}"#);
    }

    /// Each switch is its own bit: on and off again gives the set back.
    #[test]
    fn each_switch_is_one_repair() {
        for &kind in RepairKind::ALL {
            let one = RepairSet::NONE.with(kind, true);
            assert_eq!(one.kinds().collect::<Vec<_>>(), [kind]);
            assert_eq!(
                RepairSet::ALL.with(kind, false).with(kind, true),
                RepairSet::ALL
            );
            assert_eq!(RepairSet::DEFAULT.contains(kind), kind.on_by_default());
        }
        assert_eq!(RepairSet::ALL.kinds().count(), RepairKind::ALL.len());
    }

    #[test]
    fn an_unknown_repair_names_the_setting_and_the_choices() {
        let e = RepairSet::parse("edge-ties,magic").unwrap_err().to_string();
        assert!(
            e.starts_with("repairs:") && e.contains("magic") && e.contains("wait-cycles"),
            "{e}"
        );
    }
}
