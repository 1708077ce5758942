//! What a run is, decided once before it starts ([`RunPlan::new`]): the method, the
//! treatment of every mode (the structural plan of the scenario's model, and of the model
//! the run integrates, whose condensed modes have left the state), the rigid counterpart
//! that the ripple and the contact's start are measured against, and the instants at
//! which it samples its outputs and crosses its Poincaré section. Every stage of
//! [`super::simulate_cancellable`] reads it; none rebuilds a part of it.

use super::record::{output_times, schedule, section_times, Role};
use super::Method;
use crate::model::Model;
use crate::structural::StructuralPlan;

/// A run's plan (see the module docs).
pub(super) struct RunPlan<'m> {
    /// The model of the scenario, as the user described it (the summary reports on it).
    pub(super) given: &'m Model,
    /// How the run is integrated.
    pub(super) method: Method,
    /// Every mode's treatment in the given model.
    pub(super) structural: StructuralPlan,
    /// The model integrated by Radau IIA: the given one less its condensed modes.
    integrated: Option<Model>,
    /// Every mode's treatment in the integrated model (the step bounds, the error
    /// weights, the monitor).
    pub(super) applied: StructuralPlan,
    /// The given mechanism with rigid links and ideal joints.
    pub(super) rigid: Model,
    /// The instants the integrator stops at: the output samples, and the section
    /// crossings of a prescribed crank.
    pub(super) times: Vec<f64>,
    /// What each of `times` is for (empty for a free crank: every instant an output).
    pub(super) roles: Vec<Role>,
    /// The number of output samples.
    pub(super) samples: usize,
}

impl<'m> RunPlan<'m> {
    pub(super) fn new(given: &'m Model) -> Self {
        let method = Method::of(given);
        let structural = StructuralPlan::new(given);
        // Only the Radau IIA runs treat modes quasi-statically (and condense some).
        let integrated = (method == Method::Radau).then(|| structural.integrated(given));
        let model = integrated.as_ref().unwrap_or(given);
        let applied = match &integrated {
            Some(m) => StructuralPlan::new(m),
            None => structural.clone(),
        };
        let rigid = model.ideal_rigid_counterpart();
        let settings = &model.simulation;
        let outputs = output_times(settings.duration, settings.output_step);
        let samples = outputs.len();
        let (times, roles) = if model.drive.is_free() {
            (outputs, Vec::new())
        } else {
            schedule(&outputs, &section_times(model))
        };
        RunPlan {
            given,
            method,
            structural,
            integrated,
            applied,
            rigid,
            times,
            roles,
            samples,
        }
    }

    /// The model the run integrates.
    pub(super) fn model(&self) -> &Model {
        self.integrated.as_ref().unwrap_or(self.given)
    }
}
