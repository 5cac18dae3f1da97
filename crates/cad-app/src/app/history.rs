//! Undo and redo as a history of whole-document snapshots.
//!
//! A project is a small value, so snapshots are simpler and safer than inverse operations: every
//! design edit pushes the state before it, undo swaps back.

/// Undo/redo stacks of snapshots of `T`.
#[derive(Clone, Debug)]
pub struct History<T> {
    undo: Vec<T>,
    redo: Vec<T>,
    limit: usize,
}

impl<T: Clone + PartialEq> History<T> {
    /// An empty history keeping at most `limit` undo steps.
    pub fn new(limit: usize) -> Self {
        Self {
            undo: Vec::new(),
            redo: Vec::new(),
            limit: limit.max(1),
        }
    }

    /// Records that the document is about to change from `before`; clears the redo stack.
    /// False when `before` was already the last undo step (nothing recorded).
    pub fn record(&mut self, before: T) -> bool {
        if self.undo.last() == Some(&before) {
            return false;
        }
        self.undo.push(before);
        if self.undo.len() > self.limit {
            self.undo.remove(0);
        }
        self.redo.clear();
        true
    }

    /// Forgets the last undo step (one that [`History::record`] recorded for an edit that was
    /// then withdrawn).
    pub fn forget_last(&mut self) {
        self.undo.pop();
    }

    /// Steps back: returns the previous state and keeps `current` for redo.
    pub fn undo(&mut self, current: T) -> Option<T> {
        let prev = self.undo.pop()?;
        self.redo.push(current);
        Some(prev)
    }

    /// Steps forward again after an undo.
    pub fn redo(&mut self, current: T) -> Option<T> {
        let next = self.redo.pop()?;
        self.undo.push(current);
        Some(next)
    }

    /// True when there is something to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// True when there is something to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undo_redo_walks_the_snapshots() {
        let mut h = History::new(10);
        let mut doc = 1;
        h.record(doc);
        doc = 2;
        h.record(doc);
        doc = 3;
        doc = h.undo(doc).unwrap();
        assert_eq!(doc, 2);
        doc = h.undo(doc).unwrap();
        assert_eq!(doc, 1);
        assert!(h.undo(doc).is_none());
        doc = h.redo(doc).unwrap();
        assert_eq!(doc, 2);
        // a new edit drops the redo branch
        h.record(doc);
        assert!(!h.can_redo());
    }

    #[test]
    fn limit_drops_the_oldest() {
        let mut h = History::new(2);
        for i in 0..5 {
            h.record(i);
        }
        assert_eq!(h.undo(5), Some(4));
        assert_eq!(h.undo(4), Some(3));
        assert_eq!(h.undo(3), None);
    }
}
