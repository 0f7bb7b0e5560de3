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
    /// Where our base is: where the commander was first seen (see [`World::base`]).
    base: Option<Pos>,
    /// Aircraft among the enemies ever seen.
    pub enemy_aircraft_seen: u32,
    /// Enemy commanders we saw destroyed (in a game of commanders, each one an enemy beaten).
    pub enemy_commanders_destroyed: u32,
    /// The map's terrain around the base, sampled once the base is known.
    pub terrain: Terrain,
}

/// What the ground near the base and over the map is like, from the host's heights.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Terrain {
    /// Whether the host told heights at all (else nothing is known of water).
    pub known: bool,
    /// Share of sampled points over the whole map that are under water.
    pub water_share: f32,
    /// The deepest water within [`NEAR_BASE`] of the base (negative: all land, this high).
    pub deepest_near_base: f32,
    /// Sampled points under water within [`NEAR_BASE`] of the base, and their depths.
    pub water_near_base: Vec<(Pos, f32)>,
    /// Whether water by the base reaches water by the enemy's probable start (a sea rather than
    /// lakes): only then can ships built at the base fight the enemy.
    pub sea_to_enemy: bool,
}

/// Water farther than this from the base does not count for building there.
pub const NEAR_BASE: f32 = 1500.0;
/// The share of a unit's sight radius within which it surely sees (hills hide what is farther).
const SURE_SIGHT: f32 = 0.5;

impl World {
    pub fn new(game: &dyn Game) -> Self {
        let map = game.map();
        let enemy_start_guess = opposite(&map, map.start_pos);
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
            base: None,
            enemy_aircraft_seen: 0,
            enemy_commanders_destroyed: 0,
            terrain: Terrain::default(),
        };
        world.refresh_own(game);
        world.find_base(game);
        world
    }

    /// Take the base from the commander, the first time it is seen with a position; the enemy's
    /// start is then guessed as the point opposite it through the map's centre.
    fn find_base(&mut self, game: &dyn Game) {
        if self.base.is_some() {
            return;
        }
        let at = self
            .commander
            .and_then(|c| game.unit(c))
            .map(|u| u.pos)
            .filter(|&p| has_position(p));
        let Some(at) = at else {
            return;
        };
        if at.distance_2d(self.map.start_pos) > 1.0 {
            log::info!(
                "base at the commander, ({:.0}, {:.0}); the start position read ({:.0}, {:.0})",
                at.x,
                at.z,
                self.map.start_pos.x,
                self.map.start_pos.z
            );
        }
        self.base = Some(at);
        self.enemy_start_guess = opposite(&self.map, at);
        self.terrain = Terrain::sample(game, &self.map, at, self.enemy_start_guess);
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
        if self.base.is_none() {
            if self.commander.is_none() {
                self.refresh_own(game);
            }
            self.find_base(game);
        }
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
                let def = self.enemies.remove(&enemy).and_then(|e| e.def);
                if def.is_some_and(|d| self.catalog.role(d) == Role::Commander) {
                    self.enemy_commanders_destroyed += 1;
                }
            }
            _ => {}
        }
    }

    fn see_enemy(&mut self, game: &dyn Game, enemy: UnitId) {
        let Some(info) = game.unit(enemy).filter(|u| has_position(u.pos)) else {
            return;
        };
        let known = self.enemies.get(&enemy);
        let known_def = known.and_then(|e| e.def);
        if known.is_none() || (known_def.is_none() && info.def.is_some()) {
            if known.is_none() {
                self.enemies_seen += 1;
            }
            let flies = info
                .def
                .and_then(|d| self.catalog.def(d))
                .is_some_and(|d| d.can_fly);
            if flies {
                self.enemy_aircraft_seen += 1;
            }
        }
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
        // What the host no longer shows is out of sight, whatever events we missed: an enemy
        // that died unseen would otherwise stay "visible" and be attacked for the rest of the game.
        for e in self.enemies.values_mut() {
            e.visible = false;
        }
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
        // An enemy out of sight whose last place one of our units looks at now is not there: a
        // building died unseen, a unit moved on. Kept, it would be a target for ever.
        let eyes: Vec<(Pos, f32)> = game
            .own_units()
            .into_iter()
            .filter_map(|u| {
                let sight = self.catalog.def(u.def?)?.los_radius * SURE_SIGHT;
                (sight > 0.0 && has_position(u.pos)).then_some((u.pos, sight))
            })
            .collect();
        self.enemies.retain(|_, e| {
            e.visible
                || !eyes
                    .iter()
                    .any(|(at, sight)| at.distance_2d(e.pos) < *sight)
        });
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

    /// Where our base is: where the commander was first seen, else the start position.
    pub fn base(&self) -> Pos {
        self.base.unwrap_or(self.map.start_pos)
    }

    /// Where the enemy's base most likely is: the centre of the enemy factories we know of, else
    /// the point opposite our base (1v1 maps are mostly symmetric).
    pub fn enemy_base_guess(&self) -> Pos {
        let factories: Vec<Pos> = self
            .enemies
            .values()
            .filter(|e| e.def.is_some_and(|d| self.catalog.role(d) == Role::Factory))
            .map(|e| e.pos)
            .collect();
        if factories.is_empty() {
            return self.enemy_start_guess;
        }
        let n = factories.len() as f32;
        let (x, z) = factories
            .iter()
            .fold((0.0, 0.0), |(x, z), p| (x + p.x / n, z + p.z / n));
        Pos::new(x, 0.0, z)
    }

    /// Whether a metal spot lies on our side of the map: at most [`TERRITORY_BAND`] nearer the
    /// enemy's base than ours.
    pub fn on_our_side(&self, spot: Pos) -> bool {
        spot.distance_2d(self.base()) - spot.distance_2d(self.enemy_base_guess()) <= TERRITORY_BAND
    }

    /// Metal spots on our side of the map with no extractor known on them (see
    /// [`World::free_metal_spots`]): the expansion still open to our construction units.
    pub fn open_spots_on_our_side(&self, game: &dyn Game) -> usize {
        self.free_metal_spots(game, &[])
            .into_iter()
            .filter(|&s| self.on_our_side(s))
            .count()
    }

    /// Whether the base was taken from the commander yet.
    pub fn base_known(&self) -> bool {
        self.base.is_some()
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

/// The point opposite `p` through the map's centre.
fn opposite(map: &MapInfo, p: Pos) -> Pos {
    Pos::new(map.width - p.x, p.y, map.height - p.z)
}

impl Terrain {
    /// Sample heights on a grid over the map (every 256 elmos, at most 32 × 32 points); `enemy`
    /// is where the enemy probably starts.
    pub fn sample(game: &dyn Game, map: &MapInfo, base: Pos, enemy: Pos) -> Terrain {
        let step = (map.width.max(map.height) / 32.0).max(256.0);
        let mut terrain = Terrain {
            deepest_near_base: f32::NEG_INFINITY,
            ..Terrain::default()
        };
        let count = |side: f32| (side / step).ceil().max(0.0) as usize;
        let (columns, rows) = (count(map.width), count(map.height));
        // Depth of each sample, row by row (`None`: unknown).
        let mut depths = vec![None; columns * rows];
        let (mut points, mut wet) = (0u32, 0u32);
        for i in 0..columns {
            for j in 0..rows {
                let p = Pos::new((i as f32 + 0.5) * step, 0.0, (j as f32 + 0.5) * step);
                if p.x >= map.width || p.z >= map.height {
                    continue;
                }
                let Some(h) = game.elevation(p) else {
                    continue;
                };
                terrain.known = true;
                points += 1;
                let depth = -h;
                depths[j * columns + i] = Some(depth);
                if depth > 0.0 {
                    wet += 1;
                }
                if p.distance_2d(base) <= NEAR_BASE {
                    terrain.deepest_near_base = terrain.deepest_near_base.max(depth);
                    if depth > 0.0 {
                        terrain.water_near_base.push((p, depth));
                    }
                }
            }
        }
        if points > 0 {
            terrain.water_share = wet as f32 / points as f32;
        }
        // Flood the water from the samples by the base; a sea reaches one by the enemy.
        let centre = |c: usize| {
            Pos::new(
                ((c % columns) as f32 + 0.5) * step,
                0.0,
                ((c / columns) as f32 + 0.5) * step,
            )
        };
        let is_wet = |c: usize| depths[c].is_some_and(|d| d > 0.0);
        let mut reached = vec![false; depths.len()];
        let mut queue: Vec<usize> = (0..depths.len())
            .filter(|&c| is_wet(c) && centre(c).distance_2d(base) <= NEAR_BASE)
            .collect();
        for &c in &queue {
            reached[c] = true;
        }
        while let Some(c) = queue.pop() {
            if centre(c).distance_2d(enemy) <= NEAR_BASE {
                terrain.sea_to_enemy = true;
                break;
            }
            let (i, j) = (c % columns, c / columns);
            let beside = [
                (i > 0).then(|| c - 1),
                (i + 1 < columns).then(|| c + 1),
                (j > 0).then(|| c - columns),
                (j + 1 < rows).then(|| c + columns),
            ];
            for n in beside.into_iter().flatten() {
                if !reached[n] && is_wet(n) {
                    reached[n] = true;
                    queue.push(n);
                }
            }
        }
        terrain
    }

    /// The deepest water near the base to plan with: unknown terrain rules nothing out.
    pub fn usable_depth_near_base(&self) -> f32 {
        if self.known {
            self.deepest_near_base
        } else {
            f32::INFINITY
        }
    }

    /// Whether a type that needs `min_depth` of water could be built near the base: unknown
    /// terrain does not rule it out (the host's site search then decides).
    pub fn has_water_near_base(&self, min_depth: f32) -> bool {
        !self.known || self.deepest_near_base >= min_depth
    }
}

/// Whether the host gave a real position: the engine reports (0, 0, 0) for enemies whose position it
/// does not reveal, and a target in the map's corner would lead groups astray.
fn has_position(pos: Pos) -> bool {
    pos.x.is_finite() && pos.z.is_finite() && !(pos.x == 0.0 && pos.y == 0.0 && pos.z == 0.0)
}

/// A construction unit's metal spot may be at most this much nearer the enemy's base than ours
/// (unless our army is superior there).
pub const TERRITORY_BAND: f32 = 300.0;
/// An extractor closer than this to a spot's centre takes the spot.
pub const SPOT_TAKEN_DISTANCE: f32 = 48.0;
/// How far from a metal spot's centre an extractor may stand and still take its metal.
pub const SPOT_SITE_TOLERANCE: f32 = 24.0;

/// The host's build site for `def` near `near` within `radius` that covers none of `spots`:
/// when the nearest site covers one, the search starts again from points around `near`.
pub fn site_off_metal_spots(
    game: &dyn Game,
    catalog: &Catalog,
    spots: &[Pos],
    def: UnitDefId,
    near: Pos,
    radius: f32,
) -> Option<Pos> {
    let around = (1..=SPOT_AVOIDING_RINGS).flat_map(|ring| {
        (0..8).map(move |i| {
            let angle = i as f32 * std::f32::consts::FRAC_PI_4;
            let d = ring as f32 * SPOT_AVOIDING_STEP;
            Pos::new(near.x + d * angle.cos(), near.y, near.z + d * angle.sin())
        })
    });
    std::iter::once(near)
        .chain(around)
        .filter_map(|centre| game.find_build_site(def, centre, radius))
        .find(|&site| !catalog.covers_metal_spot(def, site, spots))
}

/// Rings of points around the first point that [`site_off_metal_spots`] searches from...
const SPOT_AVOIDING_RINGS: usize = 2;
/// ...this far apart (elmos).
const SPOT_AVOIDING_STEP: f32 = 128.0;
