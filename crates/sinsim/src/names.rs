//! One name table per enum of the scenario and command-line vocabulary, so that a spelling lives in one
//! place: the parser, the writer, the messages ("allowed: …"), the command line and the GUI's menus all
//! read the same table.

/// An enum whose values are spelled by fixed names in files and on the command line.
pub trait Named: Sized + Copy + PartialEq + 'static {
    /// Every value with its name, in the order menus and messages list them.
    const ALL: &'static [(&'static str, Self)];

    /// The name of this value.
    fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(_, v)| *v == self)
            .map(|(n, _)| *n)
            .expect("every value is in its name table")
    }

    /// The value named `name`, if any.
    fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
    }

    /// The names, in table order.
    fn names() -> Vec<&'static str> {
        Self::ALL.iter().map(|(n, _)| *n).collect()
    }

    /// The names joined for an "allowed: …" message.
    fn allowed() -> String {
        Self::names().join(", ")
    }

    /// The names quoted for a "use …" message: `"a" or "b"`, `"a", "b" or "c"`.
    fn choices() -> String {
        let q: Vec<String> = Self::names().iter().map(|n| format!("\"{n}\"")).collect();
        match q.split_last() {
            None => String::new(),
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        }
    }
}

/// A number as a message shows it: plainly between 1e-4 and 1e9, else in exponent form (1e-320, 1e308),
/// never as hundreds of digits, and zero as 0 (never "-0", which a sum of rounded terms can give).
pub fn shown_number(x: f64) -> String {
    let x = x + 0.0;
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e9).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::shown_number;

    #[test]
    fn numbers_are_shown_short_and_zero_without_a_sign() {
        assert_eq!(shown_number(-0.0), "0");
        assert_eq!(shown_number(0.25), "0.25");
        assert_eq!(shown_number(1e300), "1e300");
        assert_eq!(shown_number(-2e-9), "-2e-9");
    }
}
