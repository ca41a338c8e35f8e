//! The checks of a communication step that FMI 2.0 (`fmi2DoStep`) and FMI 3.0 (`fmi3DoStep`)
//! share, and the step itself: finite arguments, `h > 0`, the communication point on the FMU's
//! clock, the stop time, no overflow of the time, the model's own [`Model::validate_step`].

use crate::log::Log;
use crate::model::Model;

/// Why a step was not taken.
#[derive(Debug, Clone, PartialEq)]
pub enum StepRefused {
    /// A bad argument or a failed step: the instance moves to mode Error.
    Fail(String),
    /// The model refused the step size before anything changed: the instance stays in step mode
    /// and the importer may retry with a step the model accepts.
    Refused(String),
}

/// The tolerance for "the communication point equals the FMU's time": 1e-9 relative (at least
/// 1e-9 s), far above the rounding of summing the step sizes (about 1e-16 per step) and far
/// below any step an importer would take.
pub fn time_tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

/// Checks the step from communication point `t` by `h` (`function` names the caller in the
/// messages) and takes it: the model steps from its own time (equal to `t` within the
/// tolerance), so the time stays the start time plus the sum of the steps.
pub fn take_step<M: Model>(
    model: &mut M,
    log: &Log,
    stop_time: Option<f64>,
    function: &str,
    t: f64,
    h: f64,
) -> Result<(), StepRefused> {
    let f = function;
    let now = model.time();
    let fail = |m: String| Err(StepRefused::Fail(m));
    if !t.is_finite() || !h.is_finite() {
        return fail(format!(
            "{f}: currentCommunicationPoint = {t} and communicationStepSize = {h} \
             must be finite"
        ));
    }
    if h <= 0.0 {
        return fail(format!("{f}: communicationStepSize = {h} must be > 0"));
    }
    if (t - now).abs() > time_tolerance(now) {
        return fail(format!(
            "{f}: currentCommunicationPoint = {t} differs from the FMU's time {now} \
             (the start time plus the completed steps)"
        ));
    }
    if let Some(stop) = stop_time
        && now + h > stop + time_tolerance(stop)
    {
        return fail(format!(
            "{f}: a step of {h} from {now} passes stopTime = {stop}"
        ));
    }
    let next = now + h;
    if !next.is_finite() {
        // The FMU's time must stay a number: the model and every later check use it.
        return fail(format!(
            "{f}: a step of {h} from {now} overflows the FMU's time to {next}"
        ));
    }
    if let Err(e) = model.validate_step(h) {
        return Err(StepRefused::Refused(format!(
            "{f}: communicationStepSize = {h} refused: {e}"
        )));
    }
    model
        .do_step(now, h, log)
        .map_err(|e| StepRefused::Fail(format!("{f}: {e}")))
}
