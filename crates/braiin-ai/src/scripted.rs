//! Players with fixed scripts: the simulator's opponents, and the opening `braiin fidelity` plays
//! in the engine and in the simulator alike (brAIIn plays it with its `script` option).

use crate::ai::catalog::{cost, Catalog, Role};
use crate::ai::world::{SPOT_SITE_TOLERANCE, SPOT_TAKEN_DISTANCE};
use crate::game::{Event, Game, Order, Pos, UnitDefId, UnitId};
use crate::Player;
use std::collections::{BTreeMap, BTreeSet, VecDeque};

/// The AIOptions key that asks the AI to play a script instead: `scripted`, `metal-first` (the
/// same base built extractors first, so that energy runs short), `attacker` or `combat` (the
/// combat scenario, [`crate::combat`]).
pub const OPTION_SCRIPT: &str = "script";

/// The script the option asks for, if any; an unknown value is said and ignored.
pub fn from_options(game: &dyn Game) -> Option<Box<dyn Player + Send>> {
    let value = game.option(OPTION_SCRIPT)?;
    match value.trim() {
        "" | "none" => None,
        "scripted" => {
            log::info!("playing the scripted base instead of the learning AI");
            Some(Box::new(ScriptedOpponent::new()))
        }
        "metal-first" => {
            log::info!("playing the metal-first scripted base instead of the learning AI");
            Some(Box::new(ScriptedOpponent::metal_first()))
        }
        "attacker" => {
            log::info!("playing the scripted attacker instead of the learning AI");
            Some(Box::new(ScriptedOpponent::attacking(ATTACK_WAVE)))
        }
        "combat" => {
            let units = game
                .option(crate::combat::OPTION_COMBAT_UNITS)
                .unwrap_or_default();
            match crate::combat::CombatScript::new(&units) {
                Ok(script) => {
                    log::info!("playing the combat scenario with {units}");
                    Some(Box::new(script))
                }
                Err(e) => {
                    log::warn!("option {OPTION_SCRIPT}=combat: {e}; playing nothing");
                    Some(Box::new(IdleOpponent))
                }
            }
        }
        other => {
            log::warn!(
                "option {OPTION_SCRIPT}: '{other}' is not none, scripted, metal-first, attacker or combat; playing the AI"
            );
            None
        }
    }
}

/// Combat units at home that make the attacker's wave.
pub const ATTACK_WAVE: usize = 8;

/// Does nothing at all, like the engine's NullAI.
#[derive(Clone, Debug, Default)]
pub struct IdleOpponent;

impl Player for IdleOpponent {
    fn name(&self) -> String {
        "idle".to_string()
    }

    fn handle_event(&mut self, _game: &mut dyn Game, _event: &Event) {}
}

/// What the scripted opponent's commander builds next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Step {
    Extractor,
    Energy,
    Factory,
    Tower,
}

/// The base the scripted commander builds, in order; after it, energy and extractors alternate
/// while free spots last.
const BUILD_PLAN: [Step; 14] = [
    Step::Extractor,
    Step::Extractor,
    Step::Energy,
    Step::Extractor,
    Step::Energy,
    Step::Factory,
    Step::Tower,
    Step::Energy,
    Step::Extractor,
    Step::Tower,
    Step::Energy,
    Step::Extractor,
    Step::Energy,
    Step::Tower,
];

/// A base that spends more energy than it makes for its first minutes: extractors (each costs
/// about ten times its metal in energy) and the factory come before any energy building. It is
/// the opening that tests how a host shares energy that is short (`braiin fidelity --opening`).
const METAL_FIRST_PLAN: [Step; 10] = [
    Step::Extractor,
    Step::Extractor,
    Step::Extractor,
    Step::Factory,
    Step::Extractor,
    Step::Extractor,
    Step::Energy,
    Step::Extractor,
    Step::Tower,
    Step::Energy,
];

/// Metal spots farther than this from the start are left alone.
const EXTRACTOR_RANGE: f32 = 1200.0;
/// How far from a spot's centre its extractor may stand.
const SPOT_SEARCH: f32 = 64.0;

/// Frames between two looks for intruders.
const DEFENCE_INTERVAL: i32 = 30;
/// Enemies closer than this to the start position are attacked.
const DEFENCE_RADIUS: f32 = 1400.0;

/// A fixed, deterministic opponent: the commander builds extractors, energy, a factory and
/// defence towers; the factory makes combat units that wait near the base and attack enemies that
/// come close. It never leaves home, so it has buildings to lose and defends them.
///
/// It plays any game: what it builds is chosen from its commander's build options by the AI's
/// [`Catalog`] roles (the best extractor, the energy buildings that suit the map and the water at
/// the base, the cheapest factory of ground combat units that fits, the best tower), and each
/// factory makes the catalog's best combat unit of its own options.
#[derive(Clone, Debug, Default)]
pub struct ScriptedOpponent {
    started: bool,
    base: Pos,
    centre: Pos,
    /// Unit length vector from the base towards the map's centre (where enemies come from).
    forward: (f32, f32),
    catalog: Catalog,
    /// The map's metal spots.
    spots: Vec<Pos>,
    extractor: Option<UnitDefId>,
    /// Candidates, best first: the first one with a site is built.
    energy: Vec<UnitDefId>,
    factory: Vec<UnitDefId>,
    tower: Vec<UnitDefId>,
    /// The combat unit each factory type makes.
    fighter: BTreeMap<UnitDefId, Option<UnitDefId>>,
    commander: Option<UnitId>,
    /// Whether a commander was taken or looked for among our units.
    commander_seen: bool,
    commander_busy: bool,
    plan: VecDeque<Step>,
    towers_placed: u32,
    /// Our factories and their types.
    factories: BTreeMap<UnitId, UnitDefId>,
    fighters: BTreeSet<UnitId>,
    defending: bool,
    /// The base built in order (`None`: [`BUILD_PLAN`]).
    opening: Option<&'static [Step]>,
    /// Attack with this many combat units at a time (`None`: stay home).
    attack_wave: Option<usize>,
    /// Combat units sent to attack (no longer defending).
    attackers: BTreeSet<UnitId>,
}

impl ScriptedOpponent {
    pub fn new() -> Self {
        ScriptedOpponent::default()
    }

    /// The same base, and every `wave` combat units at home go to fight at the enemy's likely start
    /// (the mirror image of ours through the map's centre).
    pub fn attacking(wave: usize) -> Self {
        ScriptedOpponent {
            attack_wave: Some(wave.max(1)),
            ..ScriptedOpponent::default()
        }
    }

    /// The same base built in the order of [`METAL_FIRST_PLAN`]: short of energy from the start.
    pub fn metal_first() -> Self {
        ScriptedOpponent {
            opening: Some(&METAL_FIRST_PLAN),
            ..ScriptedOpponent::default()
        }
    }

    fn enemy_start(&self) -> Pos {
        Pos::new(
            self.base.x + 2.0 * (self.centre.x - self.base.x),
            self.base.y,
            self.base.z + 2.0 * (self.centre.z - self.base.z),
        )
    }

    fn init(&mut self, game: &mut dyn Game) {
        self.catalog = Catalog::new(game.unit_defs());
        let map = game.map();
        self.spots = map.metal_spots.clone();
        self.centre = Pos::new(map.width / 2.0, 0.0, map.height / 2.0);
        self.set_base(map.start_pos);
        self.plan = self
            .opening
            .unwrap_or(&BUILD_PLAN)
            .iter()
            .copied()
            .collect();
        self.started = true;
    }

    /// The base is here; "forward" points from it to the map's centre.
    fn set_base(&mut self, base: Pos) {
        self.base = base;
        let (dx, dz) = (self.centre.x - base.x, self.centre.z - base.z);
        let len = (dx * dx + dz * dz).sqrt().max(1.0);
        self.forward = (dx / len, dz / len);
    }

    fn take_commander(&mut self, game: &mut dyn Game, unit: UnitId, def: UnitDefId) {
        self.commander = Some(unit);
        self.commander_seen = true;
        // Some hosts answer no start position before the game starts: the commander is the base.
        if let Some(u) = game.unit(unit) {
            if u.pos.distance_2d(self.base) > 1.0 {
                self.set_base(u.pos);
            }
        }
        self.choose_buildings(game, def);
        self.next_build(game);
    }

    /// What the commander of type `commander` builds, from its build options.
    fn choose_buildings(&mut self, game: &dyn Game, commander: UnitDefId) {
        let catalog = &self.catalog;
        let map = game.map();
        let depth = game.elevation(self.base).map_or(0.0, |h| -h);
        self.extractor = catalog.best_extractor(commander);
        self.energy = catalog.energy_candidates(commander, &map, depth);
        let mut factories = catalog.factory_options(commander);
        // Ground factories first (the cheapest first); aircraft plants only if nothing else fits.
        factories.sort_by(|&a, &b| {
            let key = |f: UnitDefId| {
                (
                    catalog.is_air_factory(f),
                    catalog.def(f).map_or(f32::MAX, cost),
                )
            };
            let (ka, kb) = (key(a), key(b));
            ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1)).then(a.cmp(&b))
        });
        self.factory = factories;
        self.tower = catalog.defence_candidates(commander, false);
    }

    /// The combat unit a factory of type `factory` makes.
    fn fighter_of(&mut self, factory: UnitDefId) -> Option<UnitDefId> {
        let catalog = &self.catalog;
        *self
            .fighter
            .entry(factory)
            .or_insert_with(|| catalog.best_combat(factory))
    }

    /// The first of `candidates` with a site within `radius` of `near` (where the host's search
    /// puts it: unlike brAIIn's builders, the script does not keep metal spots free).
    fn site(
        game: &dyn Game,
        candidates: &[UnitDefId],
        near: Pos,
        radius: f32,
    ) -> Option<(UnitDefId, Pos)> {
        candidates
            .iter()
            .find_map(|&def| game.find_build_site(def, near, radius).map(|p| (def, p)))
    }

    /// The free metal spot nearest the base within [`EXTRACTOR_RANGE`] where an extractor fits.
    /// The spot is chosen here: the engine's build-site search knows nothing of metal.
    fn extractor_site(&self, game: &dyn Game, def: UnitDefId) -> Option<(UnitDefId, Pos)> {
        let is_extractor = |u: &crate::game::UnitInfo| {
            u.def
                .is_some_and(|d| self.catalog.role(d) == Role::MetalExtractor)
        };
        let taken: Vec<Pos> = game
            .own_units()
            .iter()
            .chain(game.enemy_units().iter())
            .filter(|u| is_extractor(u))
            .map(|u| u.pos)
            .collect();
        let mut spots: Vec<Pos> = self
            .spots
            .iter()
            .copied()
            .filter(|s| s.distance_2d(self.base) <= EXTRACTOR_RANGE)
            .filter(|s| {
                taken
                    .iter()
                    .all(|t| t.distance_2d(*s) > SPOT_TAKEN_DISTANCE)
            })
            .collect();
        spots.sort_by(|a, b| {
            a.distance_2d(self.base)
                .total_cmp(&b.distance_2d(self.base))
        });
        spots.into_iter().find_map(|s| {
            game.find_build_site(def, s, SPOT_SEARCH)
                .filter(|p| p.distance_2d(s) <= SPOT_SITE_TOLERANCE)
                .map(|p| (def, p))
        })
    }

    /// Orders `factory` (of type `def`) to make its combat unit.
    fn produce(&mut self, game: &mut dyn Game, factory: UnitId, def: UnitDefId) {
        if let Some(fighter) = self.fighter_of(def) {
            let pos = game.unit(factory).map_or(self.base, |u| u.pos);
            let _ = game.order(
                factory,
                Order::Build {
                    def: fighter,
                    pos,
                    facing: 0,
                },
            );
        }
    }

    fn ahead(&self, distance: f32, sideways: f32) -> Pos {
        let (fx, fz) = self.forward;
        Pos::new(
            self.base.x + fx * distance - fz * sideways,
            self.base.y,
            self.base.z + fz * distance + fx * sideways,
        )
    }

    /// Gives the commander its next building, skipping what cannot be placed.
    fn next_build(&mut self, game: &mut dyn Game) {
        let Some(commander) = self.commander else {
            return;
        };
        while let Some(step) = self.plan.pop_front() {
            let site = match step {
                Step::Extractor => {
                    let Some(def) = self.extractor else { continue };
                    self.extractor_site(game, def)
                }
                Step::Energy => Self::site(game, &self.energy, self.ahead(-200.0, 0.0), 700.0),
                Step::Factory => Self::site(game, &self.factory, self.ahead(220.0, 0.0), 700.0),
                Step::Tower => {
                    let side = [0.0, 160.0, -160.0, 320.0, -320.0][self.towers_placed as usize % 5];
                    self.towers_placed += 1;
                    Self::site(game, &self.tower, self.ahead(380.0, side), 300.0)
                }
            };
            let Some((def, pos)) = site else { continue };
            if game
                .order(
                    commander,
                    Order::Build {
                        def,
                        pos,
                        facing: 0,
                    },
                )
                .is_ok()
            {
                self.commander_busy = true;
                if self.plan.is_empty() {
                    self.plan.extend([Step::Energy, Step::Extractor]);
                }
                return;
            }
        }
    }

    fn rally_point(&self, unit: UnitId) -> Pos {
        let side = ((unit % 7) as f32 - 3.0) * 40.0;
        self.ahead(300.0, side)
    }

    /// Sends the combat units at intruders near the base, or back home once they are gone.
    fn defend(&mut self, game: &mut dyn Game) {
        let intruders: Vec<Pos> = game
            .enemy_units()
            .into_iter()
            .filter(|e| e.pos.distance_2d(self.base) <= DEFENCE_RADIUS)
            .map(|e| e.pos)
            .collect();
        let fighters: Vec<UnitId> = self.fighters.iter().copied().collect();
        if intruders.is_empty() {
            let home: Vec<UnitId> = fighters
                .iter()
                .copied()
                .filter(|f| !self.attackers.contains(f))
                .collect();
            if self.defending {
                for &f in &home {
                    let _ = game.order(f, Order::Move(self.rally_point(f)));
                }
                self.defending = false;
            } else if self.attack_wave.is_some_and(|w| home.len() >= w) {
                let target = self.enemy_start();
                for f in home {
                    if game.order(f, Order::Fight(target)).is_ok() {
                        self.attackers.insert(f);
                    }
                }
            }
            return;
        }
        self.defending = true;
        for f in fighters {
            if self.attackers.contains(&f) {
                continue;
            }
            let Some(me) = game.unit(f) else { continue };
            let nearest = intruders
                .iter()
                .copied()
                .min_by(|a, b| a.distance_2d(me.pos).total_cmp(&b.distance_2d(me.pos)));
            if let Some(target) = nearest {
                let _ = game.order(f, Order::Fight(target));
            }
        }
    }
}

impl Player for ScriptedOpponent {
    fn name(&self) -> String {
        if self.attack_wave.is_some() {
            "attacker"
        } else if self.opening.is_some() {
            "metal-first"
        } else {
            "scripted"
        }
        .to_string()
    }

    fn handle_event(&mut self, game: &mut dyn Game, event: &Event) {
        match *event {
            Event::Init { .. } => self.init(game),
            _ if !self.started => {}
            Event::UnitFinished { unit } => {
                let Some(def) = game.unit(unit).and_then(|u| u.def) else {
                    return;
                };
                match self.catalog.role(def) {
                    Role::Commander if self.commander.is_none() => {
                        self.take_commander(game, unit, def);
                    }
                    Role::Factory => {
                        self.factories.insert(unit, def);
                        self.produce(game, unit, def);
                    }
                    Role::Combat => {
                        self.fighters.insert(unit);
                        let _ = game.order(unit, Order::Move(self.rally_point(unit)));
                    }
                    _ => {}
                }
            }
            Event::UnitIdle { unit } => {
                if Some(unit) == self.commander {
                    self.commander_busy = false;
                    self.next_build(game);
                } else if let Some(&def) = self.factories.get(&unit) {
                    self.produce(game, unit, def);
                }
            }
            Event::UnitDestroyed { unit, .. } => {
                self.fighters.remove(&unit);
                self.attackers.remove(&unit);
                self.factories.remove(&unit);
                if Some(unit) == self.commander {
                    self.commander = None;
                }
            }
            // A host that had the commander on the map before the player started (the engine)
            // may never report it finished.
            Event::Update { .. } if self.commander.is_none() && !self.commander_seen => {
                self.commander_seen = true;
                let commander = game.own_units().into_iter().find_map(|u| {
                    let def = u.def?;
                    (u.is_finished() && self.catalog.role(def) == Role::Commander)
                        .then_some((u.id, def))
                });
                if let Some((unit, def)) = commander {
                    self.take_commander(game, unit, def);
                }
            }
            Event::Update { frame } if frame % DEFENCE_INTERVAL == 0 => {
                if !self.commander_busy {
                    self.next_build(game);
                }
                self.defend(game);
            }
            _ => {}
        }
    }
}
