//! The AI: one [`Ai`] per engine AI instance, seeing its host only through [`Game`].
//!
//! Log lines other tools grep for (formats agreed in the coordination notes; keep them stable):
//! - `BrAIIn init: team 0, game 'Name', 7 unit defs`
//! - `economy frame 300: metal 1000.0/1000.0 +1.5 -0.0, energy 1000.0/1000.0 +25.0 -0.0`
//!   (current/storage +income -usage, per resource)
//! - `built metal extractor unit 12`
//! - `BrAIIn release: reason 0`

pub mod catalog;
#[cfg(test)]
mod fake;
pub mod threat;

use crate::game::{Event, Game, Order, Pos, Resource, ResourceState, UnitDefId, UnitId};
use catalog::{Catalog, Role};
use std::collections::HashMap;

/// Frames between two economy log lines.
pub const ECONOMY_LOG_INTERVAL: i32 = 300;

/// One AI instance, playing one team.
#[derive(Default)]
pub struct Ai {
    state: Option<State>,
}

/// Everything the AI knows once the game started.
struct State {
    catalog: Catalog,
    /// Our units by id, with their type.
    own: HashMap<UnitId, UnitDefId>,
    commander: Option<UnitId>,
    /// The opening: what the commander builds first, in order.
    opening: Vec<UnitDefId>,
    /// The commander's order in progress, if any.
    pending: Option<Pending>,
}

/// A build order sent and not yet done. Orders are asynchronous: the order is done when the unit it
/// started is finished or destroyed, when the builder reports idle a while after the order, or on timeout.
struct Pending {
    sent_frame: i32,
    building: Option<UnitId>,
}

impl Ai {
    pub fn new() -> Self {
        Ai { state: None }
    }

    /// React to one event from the host.
    pub fn handle_event(&mut self, game: &mut dyn Game, event: &Event) {
        match event {
            Event::Init { team } => {
                let catalog = Catalog::new(game.unit_defs());
                log::info!(
                    "BrAIIn init: team {}, game '{}', {} unit defs",
                    team,
                    game.game_name(),
                    catalog.len()
                );
                let mut state = State {
                    catalog,
                    own: HashMap::new(),
                    commander: None,
                    opening: Vec::new(),
                    pending: None,
                };
                state.refresh_own_units(game);
                self.state = Some(state);
            }
            Event::Release { reason } => {
                log::info!("BrAIIn release: reason {reason}");
                self.state = None;
            }
            _ => {
                if let Some(state) = self.state.as_mut() {
                    state.handle(game, event);
                }
            }
        }
    }
}

impl State {
    fn handle(&mut self, game: &mut dyn Game, event: &Event) {
        match *event {
            Event::Update { frame } => {
                if frame > 0 && frame % ECONOMY_LOG_INTERVAL == 0 {
                    log_economy(game, frame);
                }
                if self.commander.is_none() && frame % 30 == 0 {
                    self.refresh_own_units(game);
                }
                if let Some(cmd) = self.commander {
                    if self.pending.is_none() && frame % 15 == 0 {
                        self.next_opening_order(game, cmd);
                    }
                    if let Some(p) = &self.pending {
                        // An order that never showed up as a construction: give up on it.
                        if p.building.is_none() && frame - p.sent_frame > 30 * 60 {
                            self.pending = None;
                        }
                    }
                }
            }
            Event::UnitCreated { unit, builder } => {
                if let Some(info) = game.unit(unit) {
                    if let Some(def) = info.def {
                        self.own.insert(unit, def);
                    }
                }
                if builder.is_some() && builder == self.commander {
                    if let Some(p) = self.pending.as_mut() {
                        if p.building.is_none() {
                            p.building = Some(unit);
                            if !self.opening.is_empty() {
                                self.opening.remove(0);
                            }
                        }
                    }
                }
            }
            Event::UnitFinished { unit } => {
                let def = self
                    .own
                    .get(&unit)
                    .copied()
                    .or_else(|| game.unit(unit).and_then(|u| u.def));
                if self
                    .pending
                    .as_ref()
                    .is_some_and(|p| p.building == Some(unit))
                {
                    self.pending = None;
                }
                if let Some(def) = def {
                    self.own.insert(unit, def);
                    match self.catalog.role(def) {
                        Role::MetalExtractor => log::info!("built metal extractor unit {unit}"),
                        Role::EnergyProducer => log::info!("built energy producer unit {unit}"),
                        _ => {}
                    }
                }
            }
            // Idle soon after an order may predate it; only a later idle ends the order.
            Event::UnitIdle { unit }
                if Some(unit) == self.commander
                    && self
                        .pending
                        .as_ref()
                        .is_some_and(|p| game.frame() - p.sent_frame > 30) =>
            {
                self.pending = None;
            }
            Event::UnitDestroyed { unit, .. } => {
                if self
                    .pending
                    .as_ref()
                    .is_some_and(|p| p.building == Some(unit))
                {
                    self.pending = None;
                }
                self.own.remove(&unit);
                if self.commander == Some(unit) {
                    self.commander = None;
                }
            }
            _ => {}
        }
    }

    /// Read our units from the host and find the commander and its opening.
    fn refresh_own_units(&mut self, game: &dyn Game) {
        for u in game.own_units() {
            if let Some(def) = u.def {
                self.own.insert(u.id, def);
            }
        }
        let builders: Vec<(UnitId, UnitDefId)> = self
            .own
            .iter()
            .map(|(&id, &def)| (id, def))
            .filter(|&(_, def)| self.catalog.is_mobile_builder(def))
            .collect();
        // The commander: the flagged type, or else the start unit (the lowest-numbered builder).
        let commander = builders
            .iter()
            .filter(|&&(_, def)| self.catalog.role(def) == Role::Commander)
            .chain(builders.iter())
            .min_by_key(|&&(id, def)| (self.catalog.role(def) != Role::Commander, id))
            .copied();
        if let Some((id, def)) = commander {
            self.commander = Some(id);
            self.opening = [
                self.catalog.best_extractor(def),
                self.catalog.best_energy(def),
            ]
            .into_iter()
            .flatten()
            .collect();
        }
    }

    fn next_opening_order(&mut self, game: &mut dyn Game, cmd: UnitId) {
        let Some(&def) = self.opening.first() else {
            return;
        };
        let Some(me) = game.unit(cmd) else {
            return;
        };
        let site = if self.catalog.role(def) == Role::MetalExtractor {
            let taken: Vec<Pos> = game
                .own_units()
                .into_iter()
                .chain(game.enemy_units())
                .filter(|u| {
                    u.def
                        .is_some_and(|d| self.catalog.role(d) == Role::MetalExtractor)
                })
                .map(|u| u.pos)
                .collect();
            let mut spots = game.map().metal_spots;
            spots.retain(|s| taken.iter().all(|t| t.distance_2d(*s) > 48.0));
            spots.sort_by(|a, b| a.distance_2d(me.pos).total_cmp(&b.distance_2d(me.pos)));
            spots
                .into_iter()
                .find_map(|s| game.find_build_site(def, s, 64.0))
        } else {
            game.find_build_site(def, me.pos, 600.0)
        };
        let Some(pos) = site else {
            log::warn!("no build site for unit def {} near unit {cmd}", def.0);
            self.opening.remove(0);
            return;
        };
        match game.order(
            cmd,
            Order::Build {
                def,
                pos,
                facing: 0,
            },
        ) {
            Ok(()) => {
                self.pending = Some(Pending {
                    sent_frame: game.frame(),
                    building: None,
                })
            }
            Err(e) => log::warn!("build order for unit {cmd} failed: {e}"),
        }
    }
}

fn log_economy(game: &dyn Game, frame: i32) {
    let part = |r: Resource| match game.economy(r) {
        Ok(ResourceState {
            current,
            income,
            usage,
            storage,
        }) => format!("{current:.1}/{storage:.1} +{income:.1} -{usage:.1}"),
        Err(e) => format!("unknown ({e})"),
    };
    log::info!(
        "economy frame {frame}: metal {}, energy {}",
        part(Resource::Metal),
        part(Resource::Energy)
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::Pos;
    use fake::FakeGame;

    #[test]
    fn commander_builds_extractor_on_nearest_spot_then_energy() {
        let mut game = FakeGame::new(catalog::tests::test_defs());
        let cmd = game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
        let mut ai = Ai::new();
        ai.handle_event(&mut game, &Event::Init { team: 0 });
        game.run_to(&mut ai, 20);
        let orders = game.build_orders();
        assert_eq!(orders.len(), 1, "{orders:?}");
        assert_eq!(orders[0], (cmd, UnitDefId(4), Pos::new(600.0, 0.0, 500.0)));
        // The construction starts and finishes; then comes the energy building.
        let mex = game.spawn(4, Pos::new(600.0, 0.0, 500.0), 0);
        ai.handle_event(
            &mut game,
            &Event::UnitCreated {
                unit: mex,
                builder: Some(cmd),
            },
        );
        game.run_to(&mut ai, 30);
        assert_eq!(game.build_orders().len(), 1, "no new order while building");
        ai.handle_event(&mut game, &Event::UnitFinished { unit: mex });
        game.run_to(&mut ai, 50);
        let orders = game.build_orders();
        assert_eq!(orders.len(), 2, "{orders:?}");
        assert_eq!((orders[1].0, orders[1].1), (cmd, UnitDefId(5)));
    }
}
