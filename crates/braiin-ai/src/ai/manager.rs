//! The shape every manager of the AI has: one method per kind of event, each empty unless the
//! manager cares, and a small schedule for work that runs every so many frames.
//!
//! [`Brain`](super) updates the world model and the threat map first, then hands each event to the
//! managers in a fixed order through [`dispatch`], with a [`Context`] that lends them the host and
//! what the AI knows.

use super::threat::ThreatMap;
use super::world::World;
use crate::game::{Event, Game, UnitId};

/// What a manager sees while it handles an event: the host to order through, and the shared
/// knowledge (read only: the world model and the threat map are updated before the managers run).
pub struct Context<'a> {
    pub game: &'a mut dyn Game,
    pub world: &'a World,
    pub threat: &'a ThreatMap,
}

impl Context<'_> {
    /// The current game frame.
    pub fn frame(&self) -> i32 {
        self.game.frame()
    }
}

/// A part of the AI that reacts to events. Every method has an empty default, so a manager names
/// only the events it cares about.
pub trait Manager {
    /// A game frame passed.
    fn on_update(&mut self, _ctx: &mut Context, _frame: i32) {}
    /// A unit of ours was started (by `builder`, if a builder or factory made it).
    fn on_unit_created(&mut self, _ctx: &mut Context, _unit: UnitId, _builder: Option<UnitId>) {}
    /// A unit of ours is finished.
    fn on_unit_finished(&mut self, _ctx: &mut Context, _unit: UnitId) {}
    /// A unit of ours has nothing left to do.
    fn on_unit_idle(&mut self, _ctx: &mut Context, _unit: UnitId) {}
    /// A unit of ours could not reach where it was sent.
    fn on_unit_move_failed(&mut self, _ctx: &mut Context, _unit: UnitId) {}
    /// A unit of ours was destroyed (by `attacker`, if known).
    fn on_unit_destroyed(&mut self, _ctx: &mut Context, _unit: UnitId, _attacker: Option<UnitId>) {}
    /// An enemy unit was destroyed (by `attacker`, if known).
    fn on_enemy_destroyed(
        &mut self,
        _ctx: &mut Context,
        _enemy: UnitId,
        _attacker: Option<UnitId>,
    ) {
    }
    /// Every event, before the method for its kind: for managers that follow all of them (the
    /// target selector's bookkeeping).
    fn on_any(&mut self, _ctx: &mut Context, _event: &Event) {}
}

/// Hands `event` to `manager`: first [`Manager::on_any`], then the method for its kind.
pub fn dispatch(manager: &mut dyn Manager, ctx: &mut Context, event: &Event) {
    manager.on_any(ctx, event);
    match *event {
        Event::Update { frame } => manager.on_update(ctx, frame),
        Event::UnitCreated { unit, builder } => manager.on_unit_created(ctx, unit, builder),
        Event::UnitFinished { unit } => manager.on_unit_finished(ctx, unit),
        Event::UnitIdle { unit } => manager.on_unit_idle(ctx, unit),
        Event::UnitMoveFailed { unit } => manager.on_unit_move_failed(ctx, unit),
        Event::UnitDestroyed { unit, attacker } => manager.on_unit_destroyed(ctx, unit, attacker),
        Event::EnemyDestroyed { enemy, attacker } => {
            manager.on_enemy_destroyed(ctx, enemy, attacker)
        }
        _ => {}
    }
}

/// Work that is due every `interval` frames, on the frames whose remainder is `offset`: different
/// kinds of work get different offsets so that no single frame carries them all.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Every {
    pub interval: i32,
    pub offset: i32,
}

/// Work due every `interval` frames, on frame `offset` of each cycle.
pub const fn every(interval: i32, offset: i32) -> Every {
    Every { interval, offset }
}

impl Every {
    /// Whether the work is due on `frame` (never before the first frame of the game, nor on
    /// negative frames; a non-positive interval is never due).
    pub fn due(self, frame: i32) -> bool {
        self.interval > 0 && frame >= 0 && frame.rem_euclid(self.interval) == self.offset
    }

    /// Due on `frame`, and not on the game's very first frame.
    pub fn due_after_start(self, frame: i32) -> bool {
        frame > 0 && self.due(frame)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_is_due_once_per_interval_on_its_offset() {
        let e = every(30, 7);
        let due: Vec<i32> = (0..100).filter(|&f| e.due(f)).collect();
        assert_eq!(due, vec![7, 37, 67, 97]);
        assert!(!every(0, 0).due(0), "a zero interval is never due");
        assert!(!every(30, 7).due(-23), "negative frames are never due");
        assert!(every(300, 0).due(0) && !every(300, 0).due_after_start(0));
        assert!(every(300, 0).due_after_start(300));
    }

    #[derive(Default)]
    struct Counts {
        updates: Vec<i32>,
        finished: Vec<UnitId>,
        any: usize,
    }

    impl Manager for Counts {
        fn on_update(&mut self, _ctx: &mut Context, frame: i32) {
            self.updates.push(frame);
        }
        fn on_unit_finished(&mut self, _ctx: &mut Context, unit: UnitId) {
            self.finished.push(unit);
        }
        fn on_any(&mut self, _ctx: &mut Context, _event: &Event) {
            self.any += 1;
        }
    }

    #[test]
    fn dispatch_calls_the_method_of_the_event_kind_after_on_any() {
        let mut game = super::super::fake::FakeGame::new(super::super::catalog::tests::test_defs());
        let world = World::new(&game);
        let threat = ThreatMap::new(2048.0, 2048.0, 8, 8, Default::default()).unwrap();
        let mut ctx = Context {
            game: &mut game,
            world: &world,
            threat: &threat,
        };
        let mut m = Counts::default();
        for event in [
            Event::Update { frame: 5 },
            Event::UnitFinished { unit: 3 },
            Event::UnitIdle { unit: 3 },
        ] {
            dispatch(&mut m, &mut ctx, &event);
        }
        assert_eq!(m.updates, vec![5]);
        assert_eq!(m.finished, vec![3]);
        assert_eq!(m.any, 3);
    }
}
