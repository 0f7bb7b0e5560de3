//! Who plays a team: brAIIn itself, a scripted opponent, or nobody.

use braiin_ai::game::{Event, Game, Order, Pos, UnitDef, UnitDefId, UnitId};
pub use braiin_ai::Player;
use std::collections::{BTreeSet, VecDeque};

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

/// Frames between two looks for intruders.
const DEFENCE_INTERVAL: i32 = 30;
/// Enemies closer than this to the start position are attacked.
const DEFENCE_RADIUS: f32 = 1400.0;

/// A fixed, deterministic opponent: the commander builds extractors, solar collectors, a lab and
/// laser towers; the lab makes combat units that wait near the base and attack enemies that come
/// close. It never leaves home, so it has buildings to lose and defends them.
#[derive(Clone, Debug, Default)]
pub struct ScriptedOpponent {
    started: bool,
    base: Pos,
    centre: Pos,
    /// Unit length vector from the base towards the map's centre (where enemies come from).
    forward: (f32, f32),
    extractor: Option<UnitDefId>,
    energy: Option<UnitDefId>,
    factory: Option<UnitDefId>,
    tower: Option<UnitDefId>,
    fighter: Option<UnitDefId>,
    commander: Option<UnitId>,
    commander_busy: bool,
    plan: VecDeque<Step>,
    towers_placed: u32,
    factories: BTreeSet<UnitId>,
    fighters: BTreeSet<UnitId>,
    defending: bool,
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

    fn enemy_start(&self) -> Pos {
        Pos::new(
            self.base.x + 2.0 * (self.centre.x - self.base.x),
            self.base.y,
            self.base.z + 2.0 * (self.centre.z - self.base.z),
        )
    }

    fn init(&mut self, game: &mut dyn Game) {
        let defs = game.unit_defs();
        let first = |f: &dyn Fn(&UnitDef) -> bool| defs.iter().find(|d| f(d)).map(|d| d.id);
        self.extractor = first(&|d| d.extracts_metal > 0.0 && d.speed <= 0.0);
        self.energy = first(&|d| d.energy_make > 0.0 && d.speed <= 0.0 && d.weapons.is_empty());
        self.factory = first(&|d| d.is_builder && d.speed <= 0.0 && !d.build_options.is_empty());
        self.tower = first(&|d| !d.weapons.is_empty() && d.speed <= 0.0);
        self.fighter = first(&|d| !d.weapons.is_empty() && d.speed > 0.0 && !d.is_commander);
        let map = game.map();
        self.base = map.start_pos;
        self.centre = Pos::new(map.width / 2.0, 0.0, map.height / 2.0);
        let (dx, dz) = (
            map.width / 2.0 - self.base.x,
            map.height / 2.0 - self.base.z,
        );
        let len = (dx * dx + dz * dz).sqrt().max(1.0);
        self.forward = (dx / len, dz / len);
        self.plan = BUILD_PLAN.iter().copied().collect();
        self.started = true;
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
            let (def, site) = match step {
                Step::Extractor => {
                    let Some(def) = self.extractor else { continue };
                    (def, game.find_build_site(def, self.base, 1200.0))
                }
                Step::Energy => {
                    let Some(def) = self.energy else { continue };
                    (
                        def,
                        game.find_build_site(def, self.ahead(-200.0, 0.0), 700.0),
                    )
                }
                Step::Factory => {
                    let Some(def) = self.factory else { continue };
                    (
                        def,
                        game.find_build_site(def, self.ahead(220.0, 0.0), 700.0),
                    )
                }
                Step::Tower => {
                    let Some(def) = self.tower else { continue };
                    let side = [0.0, 160.0, -160.0, 320.0, -320.0][self.towers_placed as usize % 5];
                    self.towers_placed += 1;
                    (
                        def,
                        game.find_build_site(def, self.ahead(380.0, side), 300.0),
                    )
                }
            };
            let Some(pos) = site else { continue };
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

    /// Orders factory `unit` to build a fighter (at the factory's position), if there is a fighter type.
    fn build_fighter(&self, game: &mut dyn Game, unit: UnitId) {
        if let Some(fighter) = self.fighter {
            let pos = game.unit(unit).map_or(self.base, |u| u.pos);
            let _ = game.order(
                unit,
                Order::Build {
                    def: fighter,
                    pos,
                    facing: 0,
                },
            );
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
                let defs = game.unit_defs();
                let Some(d) = defs.iter().find(|d| d.id == def) else {
                    return;
                };
                if d.is_commander && self.commander.is_none() {
                    self.commander = Some(unit);
                    self.next_build(game);
                } else if Some(def) == self.factory {
                    self.factories.insert(unit);
                    self.build_fighter(game, unit);
                } else if Some(def) == self.fighter {
                    self.fighters.insert(unit);
                    let _ = game.order(unit, Order::Move(self.rally_point(unit)));
                }
            }
            Event::UnitIdle { unit } => {
                if Some(unit) == self.commander {
                    self.commander_busy = false;
                    self.next_build(game);
                } else if self.factories.contains(&unit) {
                    self.build_fighter(game, unit);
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
