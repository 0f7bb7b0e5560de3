//! One builder's task: what it was ordered to build, since when, and how it ended; the timeout
//! an order gets from the builder's speed and build power.

use super::*;

/// What a task builds: one of the builders' actions, or an energy converter the rules asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskKind {
    Action(BuildAction),
    Converter,
}

impl TaskKind {
    pub fn name(self) -> &'static str {
        match self {
            TaskKind::Action(a) => a.name(),
            TaskKind::Converter => "energy converter",
        }
    }
}

/// A build order of one builder, sent and not yet done.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    pub kind: TaskKind,
    pub def: UnitDefId,
    pub site: Pos,
    pub sent_frame: i32,
    /// The construction it started, once the host reported it.
    pub building: Option<UnitId>,
    /// The frame after which the task is given up.
    pub deadline: i32,
}

#[derive(Default)]
pub(super) struct BuilderAgent {
    pub(super) agent: Agent,
    pub(super) task: Option<Task>,
    /// Do not decide before this frame (after a failed order, or while held by another manager).
    pub(super) wait_until: i32,
    /// Helping (assisting, guarding, patrolling) since and until these frames.
    pub(super) helping_since: i32,
    pub(super) helping_until: i32,
}

/// How a builder's action ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskEnd {
    Finished,
    Failed,
}

/// Frames a build order may take before it is given up: walking at half speed, building at a third of
/// the builder's rate (shortages slow construction), plus a minute.
pub(super) fn deadline_frames(
    catalog: &Catalog,
    builder: UnitDefId,
    target: UnitDefId,
    distance: f32,
) -> i32 {
    let (speed, work) = catalog
        .def(builder)
        .map(|d| (d.speed.max(0.1), d.worker_time.max(1.0)))
        .unwrap_or((1.0, 1.0));
    let build_time = catalog.def(target).map(|d| d.build_time).unwrap_or(0.0);
    let secs = distance / (speed * 0.5) + build_time / work * 3.0 + 60.0;
    (secs * 30.0).min(30.0 * 60.0 * 10.0) as i32
}

pub(super) trait AbandonIfPending {
    fn abandon_if_pending(&mut self);
}

impl AbandonIfPending for Agent {
    /// A still-pending step (its task vanished without an end) is dropped, not learned from.
    fn abandon_if_pending(&mut self) {
        if self.pending().is_some() {
            self.abandon();
        }
    }
}
