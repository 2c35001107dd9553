//! Undo / redo (Ctrl+Z, Ctrl+Shift+Z) as a stack of snapshots of the editor's editable state.
//!
//! The editor compares its `EditState` before and after each frame; a frame that changed it records the
//! state from before. While a pointer gesture is in progress (a landmark or slider drag) the changes
//! coalesce into one step, recorded when the gesture ends, so one drag is one undo. The state is small
//! (twelve landmarks, a few choices, the animation sliders), so whole snapshots are simpler and exact where commands
//! would have to invert each edit.

use super::state::{AnimControls, Landmarks};
use crate::adapt::Method;

/// Everything an undo step restores: the user's edits, not what was computed from them.
#[derive(Clone, Debug, PartialEq)]
pub struct EditState {
    /// Both sides' landmarks.
    pub landmarks: Landmarks,
    /// The adaptation method.
    pub method: Method,
    /// Live rerun while dragging.
    pub live: bool,
    /// The Animate panel's sliders and expression choices.
    pub anim: AnimControls,
    /// The Tune panel's eye and teeth edits.
    pub tuning: crate::model::tune::Tuning,
    /// The scan's unit as stated; `None`: unknown (estimated from the IOD).
    pub units: Option<String>,
}

/// The undo and redo stacks.
#[derive(Clone, Debug)]
pub struct UndoStack<T> {
    undo: Vec<T>,
    redo: Vec<T>,
    /// The state before the gesture in progress changed it.
    pending: Option<T>,
    limit: usize,
}

impl<T> Default for UndoStack<T> {
    fn default() -> Self {
        Self {
            undo: Vec::new(),
            redo: Vec::new(),
            pending: None,
            limit: 200,
        }
    }
}

impl<T: Clone + PartialEq> UndoStack<T> {
    /// One frame went from `before` to `after`; `gesture` is true while a pointer button is held.
    /// A change is recorded once no gesture holds it open.
    pub fn observe(&mut self, before: &T, after: &T, gesture: bool) {
        if self.pending.is_none() && before != after {
            self.pending = Some(before.clone());
        }
        if gesture {
            return;
        }
        if let Some(start) = self.pending.take() {
            // A drag that came back to where it started is no edit.
            if start != *after {
                self.undo.push(start);
                if self.undo.len() > self.limit {
                    self.undo.remove(0);
                }
                self.redo.clear();
            }
        }
    }

    /// The state to go back to from `current`, if any; `current` becomes redoable.
    pub fn undo(&mut self, current: &T) -> Option<T> {
        self.pending = None;
        let previous = self.undo.pop()?;
        self.redo.push(current.clone());
        Some(previous)
    }

    /// The state undone last, if any; `current` becomes undoable again.
    pub fn redo(&mut self, current: &T) -> Option<T> {
        self.pending = None;
        let next = self.redo.pop()?;
        self.undo.push(current.clone());
        Some(next)
    }

    /// Forgets all history (a new scan or generic: the old states refer to other images).
    pub fn clear(&mut self) {
        self.undo.clear();
        self.redo.clear();
        self.pending = None;
    }

    /// Steps that can be undone.
    pub fn undo_len(&self) -> usize {
        self.undo.len()
    }

    /// Steps that can be redone.
    pub fn redo_len(&self) -> usize {
        self.redo.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gesture_is_one_step_and_undo_redo_walk_the_states_exactly() {
        let mut stack = UndoStack::default();
        // A click: 0 -> 1 in one frame.
        stack.observe(&0, &1, false);
        // A drag: 1 -> 2 -> 3 over frames with the button held, then released.
        stack.observe(&1, &2, true);
        stack.observe(&2, &3, true);
        stack.observe(&3, &3, false);
        assert_eq!(stack.undo_len(), 2);
        assert_eq!(stack.undo(&3), Some(1));
        assert_eq!(stack.undo(&1), Some(0));
        assert_eq!(stack.undo(&0), None);
        assert_eq!(stack.redo(&0), Some(1));
        assert_eq!(stack.redo(&1), Some(3));
        assert_eq!(stack.redo(&3), None);
        // A new edit after an undo drops the redo branch.
        assert_eq!(stack.undo(&3), Some(1));
        stack.observe(&1, &7, false);
        assert_eq!(stack.redo_len(), 0);
        assert_eq!(stack.undo(&7), Some(1));
    }

    #[test]
    fn a_drag_back_to_its_start_records_nothing() {
        let mut stack = UndoStack::default();
        stack.observe(&5, &6, true);
        stack.observe(&6, &5, false);
        assert_eq!(stack.undo_len(), 0);
    }
}
