//! The simulation behind the Animate panel: an `Animator` built for one model, the equilibrium solve on
//! a worker, and what the panel needs to know about the model's rig. Rebuilt when the model changes.

use std::sync::Arc;

use glam::Vec3;

use crate::model::FaceModel;
use crate::sim::animator::{Animator, Controls};
/// The simulation of one model, and what the panel needs to know about its rig.
pub struct AnimRuntime {
    /// The model's address, to notice when the shown model changes.
    pub key: usize,
    /// The simulation; away on the worker while it solves.
    pub animator: Option<Animator>,
    /// A copy at rest that resolves expressions to controls while the simulation is on the worker.
    pub resolver: Animator,
    /// The equilibrium solve in flight.
    pub job: Option<std::thread::JoinHandle<(Animator, Vec<Vec3>)>>,
    /// The controls last given to the animator.
    pub applied: Option<Controls>,
    /// Rig muscle names, in rig order.
    pub names: Vec<String>,
    /// Each muscle's region.
    pub regions: Vec<String>,
    /// Each muscle's mirror twin, by index.
    pub mirror: Vec<Option<usize>>,
    /// The posed skin, model coordinates, with a counter that changes when it does.
    pub posed: (usize, Arc<Vec<Vec3>>),
    /// The largest jaw opening of the rig, degrees.
    pub max_jaw_deg: f32,
    /// The jaw opening of the posed skin, degrees (the lower teeth and mandible follow it).
    pub posed_jaw_deg: f32,
}

impl AnimRuntime {
    /// Sets up the simulation of `model`.
    pub fn new(model: &Arc<FaceModel>) -> Result<Self, String> {
        let animator =
            Animator::new(model).map_err(|e| format!("cannot animate the model: {e}"))?;
        let muscles = &model.rig.muscles;
        let names: Vec<String> = muscles.iter().map(|m| m.name().to_owned()).collect();
        let (regions, mirror) = muscles
            .iter()
            .map(|m| {
                let (region, twin) = match m {
                    crate::io::rig::Muscle::Linear(l) => (&l.region, &l.mirror),
                    crate::io::rig::Muscle::Sphincter(s) => (&s.region, &s.mirror),
                };
                let twin = twin
                    .as_ref()
                    .and_then(|t| names.iter().position(|n| n == t));
                (region.clone(), twin)
            })
            .unzip();
        let posed = Arc::new(animator.skin_positions());
        Ok(Self {
            key: Arc::as_ptr(model) as usize,
            max_jaw_deg: animator.max_jaw_deg(),
            resolver: animator.clone(),
            animator: Some(animator),
            job: None,
            applied: None,
            names,
            regions,
            mirror,
            posed: (1, posed),
            posed_jaw_deg: 0.0,
        })
    }
}
