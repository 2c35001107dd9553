//! Notices: raising them, the Notices area's list and what its buttons do.

use super::Editor;
use crate::adapt::pipeline::filled_warnings;
use crate::app::notices::{log_notice, notice_area, EDIT_NOTICES_KEPT};
use crate::app::state::{Level, Notice, NoticeAction, NoticeSource};
use glam::Vec2;

impl Editor {
    /// Adds a notice of what the user just did to the status bar (and beside the cursor when `at`
    /// is given).
    pub(in crate::app) fn notify(
        &mut self,
        level: Level,
        text: String,
        at: Option<Vec2>,
        time: f64,
    ) {
        log_notice(level, &text);
        self.view.notices.push(Notice {
            text,
            level,
            source: NoticeSource::Edit,
            action: None,
            at,
            time,
        });
        let edits = self
            .view
            .notices
            .iter()
            .filter(|n| n.source == NoticeSource::Edit)
            .count();
        if edits > EDIT_NOTICES_KEPT {
            if let Some(first) = self
                .view
                .notices
                .iter()
                .position(|n| n.source == NoticeSource::Edit)
            {
                self.view.notices.remove(first);
            }
        }
    }

    /// Replaces `source`'s notices by `items` (level, text, action): a new run's notices replace
    /// the last run's.
    pub(in crate::app) fn set_notices(
        &mut self,
        source: NoticeSource,
        items: impl IntoIterator<Item = (Level, String, Option<NoticeAction>)>,
        time: f64,
    ) {
        self.view.notices.retain(|n| n.source != source);
        for (level, text, action) in items {
            log_notice(level, &text);
            self.view.notices.push(Notice {
                text,
                level,
                source,
                action,
                at: None,
                time,
            });
        }
    }

    /// Drops the fit's and the export's notices (their result is gone).
    pub(in crate::app) fn forget_fit_notices(&mut self) {
        self.set_notices(NoticeSource::Fit, [], 0.0);
        self.set_notices(NoticeSource::Export, [], 0.0);
    }

    /// The fit's notices from a pipeline result: its warnings, the unmatched vertices' with "Show
    /// unmatched".
    pub(in crate::app) fn set_fit_notices(
        &mut self,
        adapted: Option<&crate::adapt::Adapted>,
        time: f64,
    ) {
        let Some(adapted) = adapted else {
            self.set_notices(NoticeSource::Fit, [], time);
            return;
        };
        let show_unmatched = filled_warnings(&adapted.stages.vertex_matches);
        // One "Show unmatched" (it shows every kind), on the first of these notices.
        let mut offered = false;
        let items: Vec<_> = adapted
            .warnings
            .iter()
            .map(|w| {
                let offer = !offered && show_unmatched.contains(w);
                offered |= offer;
                let action = offer.then_some(NoticeAction::ShowUnmatched);
                (Level::Warning, w.clone(), action)
            })
            .collect();
        self.set_notices(NoticeSource::Fit, items, time);
    }

    /// Empties the Notices area of everything but the standing unit notice.
    pub fn dismiss_notices(&mut self) {
        self.view.notices.retain(|n| n.level == Level::Info);
    }

    /// What the Notices area lists now, in order: the standing unit notice, then the warnings and
    /// errors of the load, the fit, the export and the last few refused edits.
    pub fn notice_area(&self) -> Vec<Notice> {
        notice_area(&self.doc, &self.view)
    }

    /// Does what a notice's button offers (`unit`: the unit chosen in "Set unit...").
    pub fn notice_action(&mut self, action: NoticeAction, unit: Option<&str>) {
        match action {
            NoticeAction::SetUnit => {
                if let Some(unit) = unit {
                    self.doc.units = Some(unit.to_owned());
                }
            }
            NoticeAction::ShowUnmatched => self.view.show_unmatched(),
        }
    }
}
