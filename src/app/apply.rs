//! `Editor::apply`: the one place where commands change the document.

use super::command::Command;
use super::editor::Editor;
use super::state::{landmark_label, Level};

impl Editor {
    /// Carries out each of `commands` in order (a panel's frame of them); failures are notices.
    pub(super) fn apply_all(&mut self, commands: Vec<Command>, time: f64) {
        for command in commands {
            // Already shown as a notice by `apply`.
            let _ = self.apply(command, time);
        }
    }

    /// Carries out `command`. What fails is also shown as a notice; the error is returned for scripts
    /// and tests.
    pub fn apply(&mut self, command: Command, time: f64) -> Result<(), String> {
        match command {
            Command::PlaceLandmark {
                side,
                index,
                pixel,
                dragging: true,
                ..
            } if self
                .doc
                .landmarks
                .side(side)
                .picks
                .get(index)
                .copied()
                .flatten()
                .is_some_and(|p| p.pixel == pixel) =>
            {
                // A drag frame whose pointer did not move changes nothing, and must not restart a
                // fit in flight.
                Ok(())
            }
            Command::PlaceLandmark {
                side,
                index,
                pixel,
                dragging,
                screen,
            } => match self.place(side, index, pixel, time) {
                Ok(()) => {
                    self.after_edit(dragging, time);
                    Ok(())
                }
                Err(message) => {
                    // A miss while dragging keeps the last good position; the message (which names
                    // the landmark) follows the cursor.
                    self.notify(Level::Error, message.clone(), screen, time);
                    Err(message)
                }
            },
            Command::PlaceScanPoint {
                index,
                located,
                screen,
            } => match self.place_scan_point(index, located) {
                Ok(()) => {
                    self.after_edit(false, time);
                    Ok(())
                }
                Err(message) => {
                    let text = format!("{}: {message}", landmark_label(index));
                    self.notify(Level::Error, text.clone(), screen, time);
                    Err(text)
                }
            },
            Command::EndDrag => {
                self.after_edit(false, time);
                Ok(())
            }
            Command::RemoveLandmark { side, index } => {
                self.remove(side, index);
                Ok(())
            }
            Command::SetMethod(method) => {
                if method != self.doc.method {
                    self.doc.method = method;
                    self.doc.inputs_changed();
                }
                Ok(())
            }
            Command::SetLive(live) => {
                self.doc.live = live;
                Ok(())
            }
            Command::Run => {
                self.run_pipeline(time);
                Ok(())
            }
            Command::Cancel => {
                self.cancel_run(time);
                Ok(())
            }
            Command::Undo => {
                self.undo(time);
                Ok(())
            }
            Command::Redo => {
                self.redo(time);
                Ok(())
            }
            Command::Open {
                kind,
                path,
                texture,
            } => {
                self.open_file_with(kind, &path, texture, time);
                Ok(())
            }
            Command::Save => {
                self.save(time);
                Ok(())
            }
            Command::SaveAsPrompt => {
                self.save_as_prompt();
                Ok(())
            }
            Command::SaveProject(path) => {
                let saved = self.save_project(&path, time);
                // The close modal's Save closes the window once the file is written, and only then.
                if std::mem::take(&mut self.project.close_after_save) && saved.is_ok() {
                    self.project.close_pending = true;
                }
                self.notify_failure(saved, time)
            }
            Command::CancelSave => {
                self.project.close_after_save = false;
                Ok(())
            }
            Command::SaveScreenshot { path, scale } => {
                let saved = self.save_screenshot(&path, scale, time).map(|_| ());
                self.notify_failure(saved, time)
            }
            Command::ExportLandmarks(path) => {
                let written = self.export_landmarks(&path).map(|()| {
                    let message = format!("exported the scan's landmarks to {}", path.display());
                    self.notify(Level::Info, message, None, time);
                });
                self.notify_failure(written, time)
            }
            Command::SaveScript(path) => {
                let written = self.save_script(&path).map(|()| {
                    let message = format!("saved the animation script to {}", path.display());
                    self.notify(Level::Info, message, None, time);
                });
                self.notify_failure(written, time)
            }
            Command::Export { kind, path } => {
                let started = self.start_export(kind, &path);
                self.notify_failure(started, time)
            }
            Command::SetUnits(units) => {
                let set = self.set_units(units.as_deref());
                self.notify_failure(set, time)
            }
            Command::TunePart { part, edit, mirror } => {
                *self.doc.tuning.get_mut(part) = edit;
                if mirror {
                    if let Some(twin) = part.twin() {
                        *self.doc.tuning.get_mut(twin) = edit.mirrored();
                    }
                }
                self.doc.refresh_tuned();
                Ok(())
            }
            Command::SetTuning(tuning) => {
                self.doc.tuning = tuning;
                self.doc.refresh_tuned();
                Ok(())
            }
            Command::SetControls(controls) => {
                self.doc.anim = controls;
                Ok(())
            }
            Command::ApplyExpression(name) => {
                self.apply_expression(&name);
                Ok(())
            }
            Command::Reblend => {
                self.set_from_expression();
                Ok(())
            }
            Command::ApplyArkitWeights(weights) => {
                self.apply_arkit_weights(&weights).inspect_err(|e| {
                    self.notify(Level::Error, e.clone(), None, time);
                })
            }
            Command::LoadArkitWeights(path) => self.load_arkit_weights(&path).inspect_err(|e| {
                self.notify(Level::Error, e.clone(), None, time);
            }),
            Command::KeySliders => {
                self.key_sliders();
                Ok(())
            }
            Command::DeleteKey => {
                self.delete_key();
                Ok(())
            }
            Command::TurnScanRender(delta) => {
                self.orbit_scan_pane(delta);
                Ok(())
            }
            Command::ScanRenderFront => {
                self.scan_pane_front();
                Ok(())
            }
            Command::DismissNotices => {
                self.dismiss_notices();
                Ok(())
            }
            Command::Notify { level, text, at } => {
                self.notify(level, text, at, time);
                Ok(())
            }
        }
    }

    /// Shows a failure as an error notice, and hands the result on.
    fn notify_failure(&mut self, result: Result<(), String>, time: f64) -> Result<(), String> {
        if let Err(message) = &result {
            self.notify(Level::Error, message.clone(), None, time);
        }
        result
    }
}
