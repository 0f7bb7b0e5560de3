//! The learned target selector of the army: the attack hierarchy of chapter 5
//! ([`choose_target`]) over what the world model knows of the enemy, with the threat map the
//! army keeps. Attacks on groups of resource buildings are learned: each one keeps an
//! [`AttackRecord`] (the chosen state, the buildings still standing, our group's health at the
//! start) and ends with `learn(state, reward)` when the group is destroyed, when our group is
//! wiped out, when it retreats, or when the remaining buildings are lost from sight.
//! When the hierarchy has nothing (no enemy known, or only other buildings), the simple rule
//! [`NearestValuable`] picks (scouting included). Until an enemy factory or commander has been
//! seen, every other group scouts for the enemy base instead of attacking what is known. Groups of
//! [`BIG_GROUP`] units or more skip the resource node and go for the base and the army.

use super::attack::{
    choose_target, cluster_buildings, AttackDecision, AttackGroup, AttackLearner, AttackRecord,
    AttackSituation, AttackTarget, BuildingGroup,
};
use super::catalog::Role;
use super::threat::{compare_threat, Side, ThreatLevel, ThreatMap};
use super::world::World;
use crate::game::{Event, Game, Pos, UnitId};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Elmos beyond a tower's range within which a group counts it.
const TOWER_MARGIN: f32 = 150.0;

/// How a group would fare at `pos`: its units' damage per second (from their types, wherever they
/// stand now) plus what of ours the map shows there, against the enemy threat the map shows there
/// (known enemy towers in reach counted twice).
/// Units of the group already near `pos` count twice, which errs on the side of attacking.
pub fn group_level(world: &World, threat: &ThreatMap, units: &[UnitId], pos: Pos) -> ThreatLevel {
    let group: f32 = units
        .iter()
        .filter_map(|u| world.own.get(u))
        .filter_map(|u| world.catalog.def(u.def))
        .map(|d| d.dps())
        .sum();
    let own = group + threat.read(Side::Own, pos);
    // Towers outrange the units of their tier and never have to close in: theirs counts twice.
    let towers: f32 = world
        .enemies
        .values()
        .filter_map(|e| Some((e.pos, world.catalog.def(e.def?)?)))
        .filter(|(_, d)| !d.can_move && d.dps() > 0.0)
        .filter(|(at, d)| at.distance_2d(pos) <= d.max_range() + TOWER_MARGIN)
        .map(|(_, d)| d.dps())
        .sum();
    compare_threat(own, threat.read(Side::Enemy, pos) + towers, threat.config())
}

/// What an attack group goes for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// The enemy unit, if the target is one (else a place to scout).
    pub unit: Option<UnitId>,
    pub pos: Pos,
}

/// What a selector is asked: a target for the group of `units` at `at`, from what the host shows,
/// what the AI knows and the threat map.
#[derive(Clone, Copy)]
pub struct Query<'a> {
    pub game: &'a dyn Game,
    pub world: &'a World,
    pub threat: &'a ThreatMap,
    pub units: &'a [UnitId],
    pub at: Pos,
}

impl<'a> Query<'a> {
    pub fn new(
        game: &'a dyn Game,
        world: &'a World,
        threat: &'a ThreatMap,
        units: &'a [UnitId],
        at: Pos,
    ) -> Self {
        Query {
            game,
            world,
            threat,
            units,
            at,
        }
    }
}

/// Picks a target for a group.
pub trait TargetSelector: Send {
    fn select(&mut self, query: &Query) -> Option<Target>;
    /// Every event, before the army handles it (learned selectors credit kills here).
    fn on_event(&mut self, _game: &dyn Game, _event: &Event) {}
    /// An attack on `target` ended (`success`: the target died; else the group retreated or was
    /// wiped out). Learned selectors learn from it, reading the group's health from `game`.
    fn attack_ended(&mut self, _game: &dyn Game, _target: &Target, _success: bool) {}
    /// The learned attack table, if the selector has one (saved with the builders' table).
    fn attack_table(&self) -> Option<&AttackLearner> {
        None
    }
}

/// The simple rule: the most valuable known enemy per distance (commander > factory > economy >
/// other buildings > units), skipping targets where the group would be inferior (if all known
/// enemies are too strong: none); with nothing known, scout the probable enemy start, then the
/// metal spots farthest from our base.
#[derive(Default)]
pub struct NearestValuable {
    scouted: Vec<Pos>,
    /// Times the probable enemy start was chosen in this round of scouting (all places once).
    start_tries: u32,
}

/// A place counts as looked at once one of our units came this close (elmos).
const SCOUTED_RADIUS: f32 = 300.0;
/// The probable enemy start is scouted again until one of our units got there, at most this many
/// times in a row (it may be out of reach): in BA against KAIK a group sent there was destroyed on
/// the way, and the next groups, the start counted as scouted, toured the far corners of the map
/// for 7 minutes while KAIK's base stood unseen where it had started.
const START_TRIES: u32 = 3;

impl TargetSelector for NearestValuable {
    fn select(&mut self, query: &Query) -> Option<Target> {
        let Query { world, threat, .. } = *query;
        // What-if queries need units the map knows (armed and finished).
        let units: Vec<UnitId> = query
            .units
            .iter()
            .copied()
            .filter(|&u| threat.contains(u))
            .collect();
        let best = world
            .enemies
            .iter()
            .filter_map(|(&id, e)| {
                let value = match e.def.map(|d| (world.catalog.role(d), world.catalog.def(d))) {
                    Some((Role::Commander, _)) => 8.0,
                    Some((Role::Factory, _)) => 5.0,
                    Some((Role::MetalExtractor | Role::EnergyProducer, _)) => 4.0,
                    Some((Role::Defence, _)) => 2.0,
                    Some((_, Some(d))) if !d.can_move => 3.0,
                    _ => 1.0,
                };
                let level = group_level(world, threat, &units, e.pos);
                if level == ThreatLevel::Inferior {
                    return None;
                }
                let score = value / (1.0 + query.at.distance_2d(e.pos) / 1000.0);
                Some((
                    score,
                    Target {
                        unit: Some(id),
                        pos: e.pos,
                    },
                ))
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, t)| t);
        if best.is_some() || !world.enemies.is_empty() {
            return best;
        }
        Some(self.scout(query.game, world))
    }
}

impl NearestValuable {
    /// The next place to look for the enemy: the probable enemy start until one of our units got
    /// there (see [`START_TRIES`]), then the metal spots farthest from our base, each once, then
    /// all over again.
    pub fn scout(&mut self, game: &dyn Game, world: &World) -> Target {
        let base = world.base();
        let start = world.enemy_start_guess;
        let start_scouted = self
            .scouted
            .iter()
            .any(|s| s.distance_2d(start) <= SCOUTED_RADIUS);
        if !start_scouted {
            let reached = world
                .own
                .keys()
                .filter_map(|&id| game.unit(id))
                .any(|u| u.pos.distance_2d(start) <= SCOUTED_RADIUS);
            if !reached && self.start_tries < START_TRIES {
                self.start_tries += 1;
                return Target {
                    unit: None,
                    pos: start,
                };
            }
            self.scouted.push(start);
        }
        let mut places = vec![start];
        let mut spots = world.map.metal_spots.clone();
        spots.sort_by(|a, b| b.distance_2d(base).total_cmp(&a.distance_2d(base)));
        places.extend(spots);
        let next = places.into_iter().find(|p| {
            self.scouted
                .iter()
                .all(|s| s.distance_2d(*p) > SCOUTED_RADIUS)
        });
        match next {
            Some(p) => {
                self.scouted.push(p);
                Target { unit: None, pos: p }
            }
            None => {
                self.scouted.clear();
                self.start_tries = 1;
                Target {
                    unit: None,
                    pos: world.enemy_start_guess,
                }
            }
        }
    }
}

/// Groups of at least this many units skip the learned resource node.
pub const BIG_GROUP: usize = 20;

/// Buildings this close to each other are attacked as one group (elmos).
pub const LINK_DISTANCE: f32 = 400.0;

/// A running attack on a group of resource buildings.
struct ActiveAttack {
    record: AttackRecord,
    /// Our units that set out on it.
    units: Vec<UnitId>,
    /// The building the group is sent to now.
    current: UnitId,
}

pub struct LearnedSelector {
    learner: AttackLearner,
    learning: bool,
    rng: ChaCha8Rng,
    fallback: NearestValuable,
    active: Vec<ActiveAttack>,
    /// Whether the next selection without a known enemy base scouts.
    scout_next: bool,
    /// Attacks learnt from in this game.
    pub attacks_learnt: u32,
}

impl LearnedSelector {
    /// `learning` off: the learner's epsilon is set to 0 and nothing is learnt.
    pub fn new(mut learner: AttackLearner, learning: bool, seed: u64) -> Self {
        if !learning {
            learner.set_epsilon(0.0);
        }
        LearnedSelector {
            learner,
            learning,
            rng: ChaCha8Rng::seed_from_u64(seed),
            fallback: NearestValuable::default(),
            active: Vec::new(),
            scout_next: false,
            attacks_learnt: 0,
        }
    }

    pub fn learner(&self) -> &AttackLearner {
        &self.learner
    }

    /// Attacks on resource groups still running.
    pub fn running(&self) -> usize {
        self.active.len()
    }

    /// End attack `i`: its reward from the kills and the health our units have left.
    fn finish(&mut self, game: &dyn Game, i: usize, why: &str) {
        let attack = self.active.swap_remove(i);
        let reward = attack.record.reward(health(game, &attack.units));
        log::debug!(
            "attack on resource group ended ({why}): {} of {} destroyed, reward {reward:.1}",
            attack.record.killed,
            attack.record.group_size
        );
        if self.learning {
            match self.learner.learn(attack.record.state, reward) {
                Ok(_) => self.attacks_learnt += 1,
                Err(e) => log::warn!("attack learning: {e}"),
            }
        }
    }

    /// The hierarchy's pick for `units` at `at`; `None` if it has nothing.
    fn decide(&mut self, query: &Query) -> Option<Target> {
        let Query {
            game,
            world,
            threat,
            ..
        } = *query;
        let mut resources = Vec::new();
        let mut production = Vec::new();
        let mut army = Vec::new();
        let mut commander = None;
        for (&id, e) in &world.enemies {
            let t = AttackTarget { id, pos: e.pos };
            match e.def.map(|d| world.catalog.role(d)) {
                Some(Role::MetalExtractor | Role::EnergyProducer) => resources.push(t),
                Some(Role::Factory) => production.push(t),
                Some(Role::Commander) => commander = Some(t),
                Some(Role::Combat) | None => army.push(t),
                _ => {}
            }
        }
        // Stable order so a seeded game replays the same choices.
        resources.sort_by_key(|t| t.id);
        production.sort_by_key(|t| t.id);
        army.sort_by_key(|t| t.id);
        // Raiding resources is for small groups: a big one goes for the base (the hierarchy's
        // production node) and the army.
        if query.units.len() >= BIG_GROUP {
            resources.clear();
        }
        let groups = cluster_buildings(&resources, LINK_DISTANCE);
        let speed = query
            .units
            .iter()
            .filter_map(|u| world.own.get(u))
            .filter_map(|u| world.catalog.def(u.def))
            .map(|d| d.speed)
            .fold(f32::INFINITY, f32::min);
        let situation = AttackSituation {
            group: AttackGroup {
                units: query.units,
                pos: query.at,
                speed: if speed.is_finite() { speed } else { 0.0 },
            },
            start: world.base(),
            resource_groups: &groups,
            production: &production,
            commander,
            army: &army,
        };
        let decision = match choose_target(&self.learner, threat, &situation, &mut self.rng) {
            Ok(d) => d?,
            Err(e) => {
                log::warn!("attack target: {e}");
                return None;
            }
        };
        let to = |t: AttackTarget| Target {
            unit: Some(t.id),
            pos: t.pos,
        };
        Some(match decision {
            AttackDecision::Resources(choice) => {
                let group: &BuildingGroup = &groups[choice.group];
                let first = group.members[0];
                self.active.push(ActiveAttack {
                    record: AttackRecord::new(choice.state, group, health(game, query.units)),
                    units: query.units.to_vec(),
                    current: first.id,
                });
                log::debug!(
                    "attack on resource group of {} (state {}, value {:.1}{})",
                    group.len(),
                    choice.state,
                    choice.value,
                    if choice.exploratory {
                        ", exploring"
                    } else {
                        ""
                    }
                );
                to(first)
            }
            AttackDecision::Commander(t)
            | AttackDecision::Production(t)
            | AttackDecision::Army(t) => to(t),
        })
    }
}

/// Total health of the units the host still shows (dead ones count 0).
fn health(game: &dyn Game, units: &[UnitId]) -> f32 {
    units
        .iter()
        .filter_map(|&u| game.unit(u))
        .map(|u| u.health.max(0.0))
        .sum()
}

impl TargetSelector for LearnedSelector {
    fn select(&mut self, query: &Query) -> Option<Target> {
        let Query { game, world, .. } = *query;
        // A group still on a resource attack goes on to the next building of that group.
        if let Some(i) = self
            .active
            .iter()
            .position(|a| a.units.iter().any(|u| query.units.contains(u)))
        {
            let next = self.active[i]
                .record
                .remaining
                .iter()
                .filter_map(|id| world.enemies.get(id).map(|e| (*id, e.pos)))
                .min_by(|a, b| {
                    a.1.distance_2d(query.at)
                        .total_cmp(&b.1.distance_2d(query.at))
                });
            match next {
                Some((id, pos)) => {
                    self.active[i].current = id;
                    return Some(Target {
                        unit: Some(id),
                        pos,
                    });
                }
                None => self.finish(game, i, "remaining buildings lost from sight"),
            }
        }
        let base_known = world.enemies.values().any(|e| {
            matches!(
                e.def.map(|d| world.catalog.role(d)),
                Some(Role::Factory | Role::Commander)
            )
        });
        if !base_known {
            self.scout_next = !self.scout_next;
            if self.scout_next {
                return Some(self.fallback.scout(query.game, world));
            }
        }
        self.decide(query).or_else(|| self.fallback.select(query))
    }

    fn on_event(&mut self, game: &dyn Game, event: &Event) {
        if let Event::EnemyDestroyed { enemy, .. } = *event {
            let mut i = 0;
            while i < self.active.len() {
                let a = &mut self.active[i];
                if a.record.on_destroyed(enemy) && a.record.is_complete() {
                    self.finish(game, i, "group destroyed");
                } else {
                    i += 1;
                }
            }
        }
    }

    fn attack_ended(&mut self, game: &dyn Game, target: &Target, success: bool) {
        // A building of the group down: the attack goes on at the next select.
        if success {
            return;
        }
        if let Some(i) = self
            .active
            .iter()
            .position(|a| Some(a.current) == target.unit)
        {
            self.finish(game, i, "retreat or group lost");
        }
    }

    fn attack_table(&self) -> Option<&AttackLearner> {
        Some(&self.learner)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ai::builders::LearningSettings;
    use crate::ai::fake::FakeGame;
    use crate::ai::threat::ThreatConfig;
    use crate::ai::{catalog, store, Ai};
    use std::path::PathBuf;

    /// A table written by `braiin experiment ch5 --episodes 4000 --eval-runs 20 --save`.
    fn ch5_table() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/attack_ch5.json")
    }

    #[test]
    fn a_table_saved_by_the_ch5_experiment_is_the_ai_start_and_is_saved_at_release() {
        let dir = tempfile::tempdir().unwrap();
        let mut game = FakeGame::new(catalog::tests::test_defs());
        game.data_dir = Some(dir.path().to_path_buf());
        game.options.insert(
            store::OPTION_PRETRAINED_ATTACK.into(),
            ch5_table().display().to_string(),
        );
        let pre = store::load_attack(&game, &LearningSettings::default());
        assert!(pre.episodes >= 4000, "{} episodes", pre.episodes);
        let learnt = (0..pre.space().state_count())
            .filter(|&s| pre.value(s).unwrap() != 0.0)
            .count();
        assert!(learnt > 10, "only {learnt} states valued");
        // Through the AI: loaded at init, written to this game's own file at release.
        game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
        let mut ai = Ai::new();
        ai.handle_event(&mut game, &Event::Init { team: 0 });
        game.run_to(&mut ai, 40);
        ai.handle_event(&mut game, &Event::Release { reason: 0 });
        let own = store::attack_table_path(&game).unwrap();
        assert!(own.ends_with("learned/Fake_Game/attack.json"), "{own:?}");
        game.options.clear();
        let reloaded = store::load_attack(&game, &LearningSettings::default());
        assert_eq!(reloaded.episodes, pre.episodes);
        for s in 0..pre.space().state_count() {
            assert_eq!(
                reloaded.value(s).unwrap(),
                pre.value(s).unwrap(),
                "state {s}"
            );
        }
    }

    #[test]
    fn a_bad_attack_table_is_kept_aside_and_learning_starts_fresh() {
        let dir = tempfile::tempdir().unwrap();
        let mut game = FakeGame::new(catalog::tests::test_defs());
        game.data_dir = Some(dir.path().to_path_buf());
        let path = store::attack_table_path(&game).unwrap();
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, b"{ not a table").unwrap();
        let fresh = store::load_attack(&game, &LearningSettings::default());
        assert_eq!(fresh.episodes, 0);
        assert_eq!(fresh.value(0).unwrap(), 0.0);
        let kept = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains("corrupt"))
            .count();
        assert_eq!(kept, 1, "the bad file is kept aside");
    }

    /// Our group of four combat units at our base, two enemy extractors close together far away,
    /// and the enemy's factory (so the enemy base is known).
    fn scene() -> (FakeGame, World, ThreatMap, Vec<UnitId>, [UnitId; 2]) {
        scene_with_base(true)
    }

    fn scene_with_base(base_known: bool) -> (FakeGame, World, ThreatMap, Vec<UnitId>, [UnitId; 2]) {
        let mut game = FakeGame::new(catalog::tests::test_defs());
        game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
        let units: Vec<UnitId> = (0..4)
            .map(|i| game.spawn(6, Pos::new(700.0 + i as f32 * 20.0, 0.0, 700.0), 0))
            .collect();
        let mexes = [
            game.spawn(4, Pos::new(3000.0, 0.0, 3000.0), 1),
            game.spawn(4, Pos::new(3150.0, 0.0, 3000.0), 1),
        ];
        if base_known {
            game.spawn(3, Pos::new(3600.0, 0.0, 3600.0), 1);
        }
        let mut world = World::new(&game);
        world.refresh_enemies(&game);
        let threat = ThreatMap::for_map(&world.map, 256.0, ThreatConfig::default()).unwrap();
        (game, world, threat, units, mexes)
    }

    fn fresh_learner(epsilon: f64) -> AttackLearner {
        let space = AttackStateSpace::new(Default::default()).unwrap();
        AttackLearner::new(space, 0.0, 0.5, epsilon).unwrap()
    }

    use super::super::attack::AttackStateSpace;

    #[test]
    fn a_resource_group_attack_is_credited_and_learnt_when_the_group_falls() {
        let (mut game, world, threat, units, mexes) = scene();
        let mut sel = LearnedSelector::new(fresh_learner(0.1), true, 1);
        let at = Pos::new(710.0, 0.0, 700.0);
        let first = sel
            .select(&Query::new(&game, &world, &threat, &units, at))
            .unwrap();
        assert!(mexes.contains(&first.unit.unwrap()), "{first:?}");
        assert_eq!(sel.running(), 1);
        let state = sel.active[0].record.state;
        // One extractor down: the attack goes on to the other one.
        let killed = first.unit.unwrap();
        game.enemies.remove(&killed);
        let event = Event::EnemyDestroyed {
            enemy: killed,
            attacker: None,
        };
        sel.on_event(&game, &event);
        sel.attack_ended(&game, &first, true);
        let mut world = world;
        world.enemies.remove(&killed);
        let next = sel
            .select(&Query::new(&game, &world, &threat, &units, at))
            .unwrap();
        let other = mexes.into_iter().find(|&m| m != killed).unwrap();
        assert_eq!(next.unit, Some(other));
        assert_eq!(sel.attacks_learnt, 0);
        // Our group lost half its health, then the second extractor falls.
        for u in &units {
            game.own.get_mut(u).unwrap().health /= 2.0;
        }
        sel.on_event(
            &game,
            &Event::EnemyDestroyed {
                enemy: other,
                attacker: None,
            },
        );
        assert_eq!((sel.attacks_learnt, sel.running()), (1, 0));
        // Algorithm 1: 2 of 2 killed, 2/3 of the maximum kill share, half the health kept.
        let reward = 100.0 * (2.0 / 3.0) * 0.5;
        let value = sel.learner().value(state).unwrap();
        assert!((value - 0.5 * reward).abs() < 1e-6, "{value}");
    }

    #[test]
    fn a_retreat_ends_the_attack_and_learning_off_changes_nothing() {
        for learning in [true, false] {
            let (game, world, threat, units, _) = scene();
            let mut sel = LearnedSelector::new(fresh_learner(0.3), learning, 2);
            if !learning {
                assert_eq!(sel.learner().selector().epsilon(), 0.0);
            }
            let at = Pos::new(710.0, 0.0, 700.0);
            let t = sel
                .select(&Query::new(&game, &world, &threat, &units, at))
                .unwrap();
            let state = sel.active[0].record.state;
            sel.attack_ended(&game, &t, false);
            assert_eq!(sel.running(), 0);
            // Nothing destroyed: reward 0, learnt only with learning on.
            assert_eq!(sel.attacks_learnt, u32::from(learning));
            assert_eq!(sel.learner().episodes, u64::from(learning));
            assert_eq!(sel.learner().value(state).unwrap(), 0.0);
        }
    }

    #[test]
    fn until_the_enemy_base_is_seen_every_other_group_scouts_for_it() {
        let (game, world, threat, units, mexes) = scene_with_base(false);
        let mut sel = LearnedSelector::new(fresh_learner(0.0), true, 3);
        let at = Pos::new(710.0, 0.0, 700.0);
        let first = sel
            .select(&Query::new(&game, &world, &threat, &units, at))
            .unwrap();
        assert_eq!(
            first,
            Target {
                unit: None,
                pos: world.enemy_start_guess
            }
        );
        let second = sel
            .select(&Query::new(&game, &world, &threat, &units, at))
            .unwrap();
        assert!(mexes.contains(&second.unit.unwrap()), "{second:?}");
        // With the base known, no group scouts while there is something to attack.
        let (game, world, threat, units, _) = scene();
        let mut sel = LearnedSelector::new(fresh_learner(0.0), true, 3);
        for _ in 0..2 {
            let t = sel
                .select(&Query::new(&game, &world, &threat, &units, at))
                .unwrap();
            assert!(t.unit.is_some(), "{t:?}");
        }
    }

    #[test]
    fn the_enemy_start_is_scouted_until_one_of_our_units_got_there() {
        let mut game = FakeGame::new(catalog::tests::test_defs());
        game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
        let world = World::new(&game);
        let start = world.enemy_start_guess;
        let mut sel = NearestValuable::default();
        // Groups sent there and lost on the way: the start again, a few times, then elsewhere.
        for _ in 0..START_TRIES {
            assert_eq!(sel.scout(&game, &world).pos, start);
        }
        let next = sel.scout(&game, &world).pos;
        assert!(next.distance_2d(start) > SCOUTED_RADIUS, "{next:?}");
        // One of our units stands there: looked at, the next place is another.
        let scout = game.spawn(6, start, 0);
        let world = World::new(&game);
        assert!(world.own.contains_key(&scout));
        let mut sel = NearestValuable::default();
        let next = sel.scout(&game, &world).pos;
        assert!(next.distance_2d(start) > SCOUTED_RADIUS, "{next:?}");
    }

    #[test]
    fn an_enemy_building_that_died_unseen_is_forgotten_once_we_look_at_its_place() {
        let mut game = FakeGame::new(catalog::tests::test_defs());
        game.defs[5].los_radius = 500.0;
        game.spawn(1, Pos::new(500.0, 0.0, 500.0), 0);
        let scout = game.spawn(6, Pos::new(700.0, 0.0, 700.0), 0);
        let far = game.spawn(4, Pos::new(3000.0, 0.0, 3000.0), 1);
        let near = game.spawn(4, Pos::new(1500.0, 0.0, 700.0), 1);
        let mut world = World::new(&game);
        world.refresh_enemies(&game);
        assert!(world.enemies[&far].visible && world.enemies[&near].visible);
        // Both leave the host's view without an event (died unseen): remembered, out of sight.
        game.enemies.clear();
        world.refresh_enemies(&game);
        assert!(!world.enemies[&far].visible && !world.enemies[&near].visible);
        // Our unit comes to one of the places and sees nothing there.
        game.own.get_mut(&scout).unwrap().pos = Pos::new(1450.0, 0.0, 700.0);
        world.refresh_enemies(&game);
        assert!(!world.enemies.contains_key(&near));
        assert!(world.enemies.contains_key(&far), "nobody looks there");
    }
}
