//! The world model the managers share: our units and their types, the enemies we know of, the map.
//! Fed by events; positions are read from the host when needed (they are not evented).

use super::catalog::{Catalog, Role};
use crate::game::{Event, Game, MapInfo, Pos, UnitDefId, UnitId};
use std::collections::BTreeMap;

/// One of our units.
#[derive(Clone, Debug, PartialEq)]
pub struct OwnUnit {
    pub def: UnitDefId,
    pub finished: bool,
    /// The unit that started building it, if the host said.
    pub builder: Option<UnitId>,
}

/// An enemy unit as last seen.
#[derive(Clone, Debug, PartialEq)]
pub struct Enemy {
    /// Unknown for a unit seen only on radar.
    pub def: Option<UnitDefId>,
    pub pos: Pos,
    /// Game frame of the last sighting.
    pub seen_frame: i32,
    /// Still in line of sight or on radar.
    pub visible: bool,
}

pub struct World {
    pub catalog: Catalog,
    pub map: MapInfo,
    pub team: i32,
    pub frame: i32,
    pub own: BTreeMap<UnitId, OwnUnit>,
    pub enemies: BTreeMap<UnitId, Enemy>,
    pub commander: Option<UnitId>,
    /// Where the enemy base probably is, before it was seen: the point mirrored through the centre.
    pub enemy_start_guess: Pos,
    /// Enemy units ever seen (each counted once).
    pub enemies_seen: u32,
}

impl World {
    pub fn new(game: &dyn Game) -> Self {
        let map = game.map();
        let enemy_start_guess = Pos::new(
            map.width - map.start_pos.x,
            map.start_pos.y,
            map.height - map.start_pos.z,
        );
        let mut world = World {
            catalog: Catalog::new(game.unit_defs()),
            map,
            team: game.team(),
            frame: game.frame(),
            own: BTreeMap::new(),
            enemies: BTreeMap::new(),
            commander: None,
            enemy_start_guess,
            enemies_seen: 0,
        };
        world.refresh_own(game);
        world
    }

    /// Re-read our units from the host (at start, and now and then to catch missed events).
    pub fn refresh_own(&mut self, game: &dyn Game) {
        let now: BTreeMap<UnitId, (UnitDefId, bool)> = game
            .own_units()
            .into_iter()
            .filter_map(|u| u.def.map(|d| (u.id, (d, u.is_finished()))))
            .collect();
        self.own.retain(|id, _| now.contains_key(id));
        for (id, (def, finished)) in now {
            let entry = self.own.entry(id).or_insert(OwnUnit {
                def,
                finished,
                builder: None,
            });
            entry.def = def;
            entry.finished = finished;
        }
        if !self.commander.is_some_and(|c| self.own.contains_key(&c)) {
            self.commander = self.find_commander();
        }
    }

    /// The flagged commander type, or else the start unit: the lowest-numbered mobile builder.
    fn find_commander(&self) -> Option<UnitId> {
        self.own
            .iter()
            .filter(|(_, u)| self.catalog.is_mobile_builder(u.def))
            .min_by_key(|&(&id, u)| (self.catalog.role(u.def) != Role::Commander, id))
            .map(|(&id, _)| id)
    }

    pub fn handle(&mut self, game: &dyn Game, event: &Event) {
        self.frame = game.frame();
        match *event {
            Event::UnitCreated { unit, builder } => {
                if let Some(def) = game.unit(unit).and_then(|u| u.def) {
                    self.own.insert(
                        unit,
                        OwnUnit {
                            def,
                            finished: false,
                            builder,
                        },
                    );
                }
            }
            Event::UnitFinished { unit } => match self.own.get_mut(&unit) {
                Some(u) => u.finished = true,
                None => {
                    if let Some(def) = game.unit(unit).and_then(|u| u.def) {
                        self.own.insert(
                            unit,
                            OwnUnit {
                                def,
                                finished: true,
                                builder: None,
                            },
                        );
                    }
                }
            },
            Event::UnitDestroyed { unit, .. } => {
                self.own.remove(&unit);
                if self.commander == Some(unit) {
                    self.commander = None;
                }
            }
            Event::UnitGiven { unit, new_team, .. } => {
                if new_team == self.team {
                    if let Some(info) = game.unit(unit) {
                        if let Some(def) = info.def {
                            self.own.insert(
                                unit,
                                OwnUnit {
                                    def,
                                    finished: info.is_finished(),
                                    builder: None,
                                },
                            );
                        }
                    }
                } else {
                    self.own.remove(&unit);
                }
            }
            Event::EnemyEnterLos { enemy }
            | Event::EnemyEnterRadar { enemy }
            | Event::EnemyCreated { enemy }
            | Event::EnemyFinished { enemy }
            | Event::EnemyDamaged { enemy, .. } => self.see_enemy(game, enemy),
            Event::EnemyLeaveLos { enemy } | Event::EnemyLeaveRadar { enemy } => {
                match game.unit(enemy) {
                    Some(_) => self.see_enemy(game, enemy),
                    None => {
                        if let Some(e) = self.enemies.get_mut(&enemy) {
                            e.visible = false;
                        }
                    }
                }
            }
            Event::EnemyDestroyed { enemy, .. } => {
                self.enemies.remove(&enemy);
            }
            _ => {}
        }
    }

    fn see_enemy(&mut self, game: &dyn Game, enemy: UnitId) {
        let Some(info) = game.unit(enemy).filter(|u| has_position(u.pos)) else {
            return;
        };
        let known = self.enemies.get(&enemy);
        if known.is_none() {
            self.enemies_seen += 1;
        }
        let known_def = known.and_then(|e| e.def);
        self.enemies.insert(
            enemy,
            Enemy {
                def: info.def.or(known_def),
                pos: info.pos,
                seen_frame: self.frame,
                visible: true,
            },
        );
    }

    /// Re-read the positions of visible enemies; forget those unseen for long (they moved on, or
    /// buildings we will see again when we come back).
    pub fn refresh_enemies(&mut self, game: &dyn Game) {
        for info in game
            .enemy_units()
            .into_iter()
            .filter(|u| has_position(u.pos))
        {
            let known_def = self.enemies.get(&info.id).and_then(|e| e.def);
            self.enemies.insert(
                info.id,
                Enemy {
                    def: info.def.or(known_def),
                    pos: info.pos,
                    seen_frame: self.frame,
                    visible: true,
                },
            );
        }
        let frame = self.frame;
        let catalog = &self.catalog;
        self.enemies.retain(|_, e| {
            let building = e
                .def
                .and_then(|d| catalog.def(d))
                .is_some_and(|d| !d.can_move);
            let max_age = if building { 30 * 60 * 10 } else { 30 * 60 };
            e.visible || frame - e.seen_frame < max_age
        });
    }

    pub fn role_of(&self, unit: UnitId) -> Option<Role> {
        self.own.get(&unit).map(|u| self.catalog.role(u.def))
    }

    /// Our finished units with `role`.
    pub fn count_finished(&self, role: Role) -> usize {
        self.own
            .values()
            .filter(|u| u.finished && self.catalog.role(u.def) == role)
            .count()
    }

    /// Whether an enemy can move (one of unknown type, seen on radar only, counts as mobile).
    pub fn is_mobile(&self, enemy: &Enemy) -> bool {
        enemy
            .def
            .and_then(|d| self.catalog.def(d))
            .map_or(true, |d| d.can_move)
    }

    /// Whether an enemy is known to be a building.
    pub fn is_building(&self, enemy: &Enemy) -> bool {
        !self.is_mobile(enemy)
    }

    /// Where our finished units of `role` stand now (as far as the host tells).
    pub fn own_positions(&self, game: &dyn Game, role: Role) -> Vec<Pos> {
        self.own
            .iter()
            .filter(|(_, u)| u.finished && self.catalog.role(u.def) == role)
            .filter_map(|(&id, _)| game.unit(id))
            .map(|u| u.pos)
            .collect()
    }

    /// Our mobile builders (the commander included), finished.
    pub fn mobile_builders(&self) -> Vec<UnitId> {
        let mut ids: Vec<UnitId> = self
            .own
            .iter()
            .filter(|(_, u)| u.finished && self.catalog.is_mobile_builder(u.def))
            .map(|(&id, _)| id)
            .collect();
        ids.sort_unstable();
        ids
    }

    /// Where our base is: the start position.
    pub fn base(&self) -> Pos {
        self.map.start_pos
    }

    /// Metal spots not taken by an extractor (ours or a known enemy's) and not in `claimed`.
    pub fn free_metal_spots(&self, game: &dyn Game, claimed: &[Pos]) -> Vec<Pos> {
        let taken: Vec<Pos> = game
            .own_units()
            .into_iter()
            .filter(|u| {
                u.def
                    .is_some_and(|d| self.catalog.role(d) == Role::MetalExtractor)
            })
            .map(|u| u.pos)
            .chain(
                self.enemies
                    .values()
                    .filter(|e| {
                        e.def
                            .is_some_and(|d| self.catalog.role(d) == Role::MetalExtractor)
                    })
                    .map(|e| e.pos),
            )
            .chain(claimed.iter().copied())
            .collect();
        self.map
            .metal_spots
            .iter()
            .copied()
            .filter(|s| {
                taken
                    .iter()
                    .all(|t| t.distance_2d(*s) > SPOT_TAKEN_DISTANCE)
            })
            .collect()
    }
}

/// Whether the host gave a real position: the engine reports (0, 0, 0) for enemies whose position it
/// does not reveal, and a target in the map's corner would lead groups astray.
fn has_position(pos: Pos) -> bool {
    pos.x.is_finite() && pos.z.is_finite() && !(pos.x == 0.0 && pos.y == 0.0 && pos.z == 0.0)
}

/// An extractor closer than this to a spot's centre takes the spot.
pub const SPOT_TAKEN_DISTANCE: f32 = 48.0;
