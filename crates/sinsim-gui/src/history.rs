//! Undo and redo of the editor's draft. The editor records each edit; keystrokes that follow each other
//! within [`GROUP_S`] are one step (undo takes back a word typed, not a letter), and a structural edit
//! (a segment added, moved, duplicated or deleted, a file opened) is always a step of its own.

use crate::draft::Draft;

/// Seconds between edits within which they are one undo step.
pub const GROUP_S: f64 = 1.0;

/// Most undo steps kept (a draft is a few kilobytes).
pub const DEPTH: usize = 500;

/// The draft's past and undone future.
#[derive(Debug, Clone)]
pub struct History {
    undo: Vec<Draft>,
    redo: Vec<Draft>,
    /// The draft as of the last recorded edit: what an edit changed from.
    current: Draft,
    /// Time of the last edit; `None` after a structural edit or an undo, so the next edit is a new step.
    last: Option<f64>,
}

impl History {
    /// A history whose present is `draft`, with nothing to undo.
    pub fn new(draft: &Draft) -> Self {
        Self {
            undo: Vec::new(),
            redo: Vec::new(),
            current: draft.clone(),
            last: None,
        }
    }

    /// Records that the draft became `draft` at time `now` [s]; `group` lets it join the previous step
    /// if that was less than [`GROUP_S`] ago. Nothing is recorded when the draft did not change.
    pub fn record(&mut self, draft: &Draft, now: f64, group: bool) {
        if *draft == self.current {
            return;
        }
        let joins = group && self.last.is_some_and(|t| now - t < GROUP_S);
        if !joins {
            self.undo
                .push(std::mem::replace(&mut self.current, draft.clone()));
            if self.undo.len() > DEPTH {
                self.undo.remove(0);
            }
        } else {
            self.current = draft.clone();
        }
        self.redo.clear();
        self.last = if group { Some(now) } else { None };
    }

    /// The draft before the last step, if any; the present goes to the redo stack.
    pub fn undo(&mut self) -> Option<Draft> {
        let prev = self.undo.pop()?;
        self.redo
            .push(std::mem::replace(&mut self.current, prev.clone()));
        self.last = None;
        Some(prev)
    }

    /// The draft the last undo took back, if any.
    pub fn redo(&mut self) -> Option<Draft> {
        let next = self.redo.pop()?;
        self.undo
            .push(std::mem::replace(&mut self.current, next.clone()));
        self.last = None;
        Some(next)
    }

    /// Whether there is a step to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is a step to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn named(n: &str) -> Draft {
        Draft {
            name: n.into(),
            ..Draft::default()
        }
    }

    #[test]
    fn keystrokes_group_and_structural_edits_do_not() {
        let mut h = History::new(&named("a"));
        // Typing "abc" within a second: one step.
        h.record(&named("ab"), 0.0, true);
        h.record(&named("abc"), 0.5, true);
        // A pause, then more typing: a second step.
        h.record(&named("abcd"), 2.0, true);
        // A structural edit right after: a step of its own.
        h.record(&named("abcde"), 2.1, false);
        h.record(&named("abcdef"), 2.2, true);
        assert_eq!(h.undo().unwrap().name, "abcde");
        assert_eq!(h.undo().unwrap().name, "abcd");
        assert_eq!(h.undo().unwrap().name, "abc");
        assert_eq!(h.undo().unwrap().name, "a");
        assert!(h.undo().is_none());
        assert_eq!(h.redo().unwrap().name, "abc");
        assert_eq!(h.redo().unwrap().name, "abcd");
        // A new edit drops what was undone.
        h.record(&named("x"), 10.0, true);
        assert!(!h.can_redo());
        assert_eq!(h.undo().unwrap().name, "abcd");
    }

    #[test]
    fn an_unchanged_draft_records_nothing_and_the_depth_is_bounded() {
        let mut h = History::new(&named("a"));
        h.record(&named("a"), 0.0, false);
        assert!(!h.can_undo());
        for k in 0..DEPTH + 10 {
            h.record(&named(&k.to_string()), k as f64 * 10.0, false);
        }
        let mut n = 0;
        while h.undo().is_some() {
            n += 1;
        }
        assert_eq!(n, DEPTH);
    }
}
