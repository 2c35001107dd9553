//! The open-file prompt opened for a kind of file.

use super::Editor;
use crate::app::prompts::OpenKind;

impl Editor {
    /// Opens the open-file prompt for `kind` (File > Open..., Ctrl+O).
    pub fn open_prompt(&mut self, kind: OpenKind) {
        self.view.open_prompt(kind);
    }
}
