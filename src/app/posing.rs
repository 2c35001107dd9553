//! What poses the face now, read from the document, the simulation and the view: the sliders, or the
//! timeline at its playhead while it is engaged. The Animate panel's work and the 3D view both ask.

use super::document::Document;
use super::jobs::Jobs;
use super::state::SidePanel;
use super::view_state::ViewState;
use crate::sim::animator::Controls;
use crate::sim::expression::Expression;

/// True while the Animate panel drives the 3D view.
pub fn animating(view: &ViewState) -> bool {
    view.side_panel == SidePanel::Animate
}

/// The controls the timeline poses the face with now, while it is engaged.
pub fn timeline_expression(doc: &Document, view: &ViewState) -> Option<Expression> {
    if !view.playback.engaged {
        return None;
    }
    Some(doc.anim.script.as_ref()?.sample(view.playback.time))
}

/// The controls that pose the face now: the timeline's at the playhead while it is engaged, else
/// the sliders'. Errs when a script key does not resolve on this rig.
pub fn posing_controls(doc: &Document, jobs: &Jobs, view: &ViewState) -> Result<Controls, String> {
    let count = jobs.anim_runtime.as_ref().map_or(0, |r| r.names.len());
    if let (Some(expression), Some(runtime)) =
        (timeline_expression(doc, view), jobs.anim_runtime.as_ref())
    {
        let mut controls = runtime
            .resolver
            .controls_for(&expression)
            .map_err(|e| e.to_string())?;
        controls.contractions.resize(count, 0.0);
        return Ok(controls);
    }
    let mut contractions = doc.anim.contractions.clone();
    contractions.resize(count, 0.0);
    Ok(Controls {
        contractions,
        jaw_deg: doc.anim.jaw_deg,
        eyelids: doc.anim.eyelids,
        eyelids_each: doc.anim.eyelids_each,
    })
}

/// Where the mandible and lower teeth are while the Animate panel poses the face (`None` at rest or
/// when not animating), as a model-space transform from rest.
pub fn posed_jaw(jobs: &Jobs, view: &ViewState) -> Option<(f32, glam::DAffine3)> {
    if !animating(view) {
        return None;
    }
    let runtime = jobs.anim_runtime.as_ref()?;
    let jaw_deg = runtime.posed_jaw_deg;
    (jaw_deg != 0.0).then(|| (jaw_deg, runtime.resolver.jaw_transform(jaw_deg)))
}
