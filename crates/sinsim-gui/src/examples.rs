//! The scenarios of `examples/`, built in: a browser has no file system to open them from, and a new
//! user finds them in the window without knowing where the repository is.

/// Name and TOML text of every example scenario.
pub const EXAMPLES: [(&str, &str); 9] = [
    ("paper", include_str!("../../../examples/paper.toml")),
    ("car", include_str!("../../../examples/car.toml")),
    ("car-gnss", include_str!("../../../examples/car-gnss.toml")),
    (
        "aerobatic",
        include_str!("../../../examples/aerobatic.toml"),
    ),
    (
        "tactical-flight",
        include_str!("../../../examples/tactical-flight.toml"),
    ),
    ("ship", include_str!("../../../examples/ship.toml")),
    (
        "ship-align",
        include_str!("../../../examples/ship-align.toml"),
    ),
    ("ship-24h", include_str!("../../../examples/ship-24h.toml")),
    ("static", include_str!("../../../examples/static.toml")),
];

/// The text of the example called `name`.
pub fn example(name: &str) -> Option<&'static str> {
    EXAMPLES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draft::Draft;

    /// Every built-in example is a scenario the editor takes (the files themselves are checked by the
    /// library's and the CLI's tests).
    #[test]
    fn every_example_opens_in_the_editor() {
        for (name, text) in EXAMPLES {
            let d = Draft::from_toml(text, name).unwrap_or_else(|e| panic!("{name}: {e}"));
            d.scenario().unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        assert!(example("paper").unwrap().contains("[[segment]]"));
    }
}
