//! The AI: one [`Ai`] per engine AI instance, seeing its host only through [`Game`].
//!
//! Small managers over one world model, each reacting to the events it cares about:
//! [`world`] (what we know), [`threat`] (the threat map), [`builders`] (base building by learning
//! agents), [`factories`] (production), [`military`] (attack groups, defence, the commander's
//! safety), [`store`] (options and learned tables across games). Each manager takes events through
//! the [`manager::Manager`] trait; periodic work runs on its own frame of a [`manager::every`]
//! schedule so no single frame carries it all.
//!
//! Log lines other tools read (their starts are the tags of [`crate::log_lines`]; keep them stable):
//! - `BrAIIn init: team 0, game 'Name', 7 unit defs`
//! - `economy frame 300: metal 1000.0/1000.0 +1.5 -0.0, energy 1000.0/1000.0 +25.0 -0.0`
//!   (current/storage +income -usage, per resource)
//! - `built metal extractor unit 12`
//! - `status frame 1800: ...` once a game minute (counts per role, the commander, the army)
//! - `BrAIIn summary: ...` and `handle_event time per frame: ...` at release
//! - `BrAIIn release: reason 0`

pub mod attack;
pub mod build_choice;
pub mod builders;
pub mod catalog;
pub mod factories;
#[cfg(test)]
pub(crate) mod fake;
pub mod learning;
pub mod manager;
pub mod military;
pub mod store;
pub mod targeting;
pub mod threat;
pub mod world;

use crate::game::{Event, Game, Pos, Resource, ResourceState};
use crate::log_lines;
use builders::{BuildAction, Builders};

/// The host's release reason when our team died.
const RELEASE_TEAM_DIED: i32 = 2;
use catalog::Role;
use factories::Factories;
use military::Military;
use std::time::{Duration, Instant};
use threat::{ThreatConfig, ThreatMap, ThreatWeapon};
use world::World;

/// Frames between two economy log lines.
pub const ECONOMY_LOG_INTERVAL: i32 = 300;
/// Frames between two status lines.
pub const STATUS_LOG_INTERVAL: i32 = 1800;

/// When the periodic work of [`Brain`] runs: each kind on its own frame of its cycle, so no single
/// frame carries it all.
mod schedule {
    use super::manager::{every, Every};
    use super::{store, ECONOMY_LOG_INTERVAL, STATUS_LOG_INTERVAL};

    pub const ECONOMY_LOG: Every = every(ECONOMY_LOG_INTERVAL, 0);
    pub const STATUS_LOG: Every = every(STATUS_LOG_INTERVAL, 0);
    pub const THREAT_REFRESH: Every = every(30, 3);
    pub const ENEMY_REFRESH: Every = every(30, 7);
    pub const OWN_REFRESH: Every = every(300, 13);
    pub const COMMANDER_HOLD: Every = every(30, 14);
    pub const SAVE_POLL: Every = every(30, 21);
    pub const SAVE: Every = every(store::SAVE_INTERVAL, 17);
}

/// One AI instance, playing one team.
#[derive(Default)]
pub struct Ai {
    brain: Option<Brain>,
    cost: FrameCost,
    /// The game file the `dump_game` option asks for, until it is written.
    dump: crate::game_file::PendingDump,
    /// The fixed script the `script` option asks for, played instead of the brain.
    script: Option<Box<dyn crate::Player + Send>>,
    /// The trace the `trace` option asks for.
    trace: Option<crate::trace::Recorder>,
}

/// Everything the AI knows and does once the game started.
struct Brain {
    world: World,
    threat: ThreatMap,
    radar_weapons: Vec<ThreatWeapon>,
    builders: Builders,
    factories: Factories,
    military: Military,
    settings: builders::LearningSettings,
    /// Games the builders' table learnt from before this one.
    games: u64,
    extractors_built: u32,
    /// The learnt tables on disk (saves, the merge base).
    tables: store::TableStore,
}

impl Ai {
    /// The military of a started game (tests read its counters).
    #[cfg(test)]
    fn military(&self) -> Option<&Military> {
        self.brain.as_ref().map(|b| &b.military)
    }

    pub fn new() -> Self {
        Ai::default()
    }

    /// React to one event from the host.
    pub fn handle_event(&mut self, game: &mut dyn Game, event: &Event) {
        let started = Instant::now();
        match event {
            Event::Init { team } => {
                if let Some(old) = self.brain.take() {
                    log::warn!("a second EVENT_INIT: the game so far ends (and is saved) first");
                    old.release(game, None);
                }
                self.dump = crate::game_file::PendingDump::from_options(game);
                self.trace = crate::trace::Recorder::from_options(game);
                self.script = crate::scripted::from_options(game);
                let defs = match self.script.as_mut() {
                    Some(script) => {
                        script.handle_event(game, event);
                        game.unit_defs().len()
                    }
                    None => {
                        let brain = Brain::new(game);
                        let defs = brain.world.catalog.len();
                        self.brain = Some(brain);
                        defs
                    }
                };
                log::info!(
                    "{}team {}, game '{}', {} unit defs",
                    log_lines::INIT_TAG,
                    team,
                    game.game_name(),
                    defs
                );
            }
            Event::Release { reason } => {
                if let Some(brain) = self.brain.take() {
                    brain.release(game, Some(*reason));
                }
                self.script = None;
                if let Some(mut trace) = self.trace.take() {
                    trace.write();
                }
                log::info!("{}", self.cost.summary());
                log::info!("{}reason {reason}", log_lines::RELEASE_TAG);
            }
            _ => {
                self.dump.on_event(game, event);
                if let Some(trace) = self.trace.as_mut() {
                    trace.on_event(game, event);
                }
                if let Some(script) = self.script.as_mut() {
                    script.handle_event(game, event);
                } else if let Some(brain) = self.brain.as_mut() {
                    brain.handle(game, event);
                }
            }
        }
        self.cost.add(game.frame(), started.elapsed());
    }

    /// The instance ends without EVENT_RELEASE (the host released it, or replaced it by a second
    /// init): what it learnt is saved as at EVENT_RELEASE. Nothing happens if it already ended.
    pub fn end(&mut self, game: &mut dyn Game) {
        if let Some(brain) = self.brain.take() {
            log::warn!("the instance ends without EVENT_RELEASE; saving what it learnt");
            brain.release(game, None);
        }
    }

    /// Whether the game started (EVENT_INIT) and has not ended.
    pub fn is_playing(&self) -> bool {
        self.brain.is_some() || self.script.is_some()
    }
}

impl Brain {
    fn new(game: &mut dyn Game) -> Self {
        let world = World::new(game);
        let mut threat = ThreatMap::for_map(&world.map, cell_size(&world), ThreatConfig::default())
            .or_else(|_| ThreatMap::new(8192.0, 8192.0, 16, 16, ThreatConfig::default()))
            .expect("a constant threat grid is valid");
        let radar_weapons = military::radar_stand_in(&world)
            .and_then(|d| world.catalog.def(d))
            .map(ThreatWeapon::of_unit)
            .unwrap_or_default();
        // Units we already have (the commander) are on the map from the start, not only once a
        // host reports them finished.
        let present: Vec<_> = world.own.keys().copied().collect();
        for unit in present {
            let finished = Event::UnitFinished { unit };
            threat.on_event(game, world.catalog.defs(), &radar_weapons, &finished);
        }
        let settings = store::settings_from_options(game);
        let model = builders::BuilderModel::standard();
        let store::Learnt {
            table,
            visits,
            spread,
            games,
            attack,
        } = store::load_game(game, &model, &settings);
        let loaded =
            store::Snapshot::of(&table, &visits, games, Some(&attack)).with_spread(&spread);
        let tables = store::TableStore::new(game, &model, loaded);
        let seed = (game.team() as u64) << 32 ^ games;
        let selector: Box<dyn targeting::TargetSelector> = match game
            .option(store::OPTION_ATTACK_SELECTOR)
            .as_deref()
            .map(str::trim)
        {
            Some("nearest") => {
                log::info!("attack groups choose the nearest valuable target (the rule)");
                Box::<targeting::NearestValuable>::default()
            }
            other => {
                if let Some(v) = other.filter(|v| *v != "learned") {
                    log::warn!(
                        "option {}: '{v}' is not learned or nearest; keeping learned",
                        store::OPTION_ATTACK_SELECTOR
                    );
                }
                Box::new(targeting::LearnedSelector::new(
                    attack,
                    settings.learning,
                    seed ^ 0x5eed,
                ))
            }
        };
        Brain {
            builders: Builders::new(table, visits, spread, settings, seed),
            factories: Factories::new(),
            military: Military::new(selector),
            world,
            threat,
            radar_weapons,
            settings,
            games,
            extractors_built: 0,
            tables,
        }
    }

    fn handle(&mut self, game: &mut dyn Game, event: &Event) {
        let commander = self.world.commander;
        self.world.handle(game, event);
        self.threat
            .on_event(game, self.world.catalog.defs(), &self.radar_weapons, event);
        if let Event::Update { frame } = *event {
            self.periodic(game, frame);
        }
        if let Event::UnitDestroyed { unit, attacker } = *event {
            if Some(unit) == commander {
                let by = attacker
                    .and_then(|a| self.world.enemies.get(&a))
                    .and_then(|e| e.def)
                    .and_then(|d| self.world.catalog.def(d))
                    .map_or("unknown", |d| d.name.as_str());
                let near = self.enemies_near(self.world.base(), 800.0);
                log::info!(
                    "commander destroyed at frame {} by {by}; {near} enemies within 800 of the base",
                    game.frame()
                );
            }
        }
        if let Event::UnitFinished { unit } = *event {
            match self.world.role_of(unit) {
                Some(Role::MetalExtractor) => {
                    self.extractors_built += 1;
                    log::info!("built metal extractor unit {unit}");
                }
                Some(Role::EnergyProducer) => log::info!("built energy producer unit {unit}"),
                Some(Role::Factory) => log::info!("built factory unit {unit}"),
                _ => {}
            }
        }
        let mut ctx = manager::Context {
            game,
            world: &self.world,
            threat: &self.threat,
        };
        manager::dispatch(&mut self.builders, &mut ctx, event);
        self.factories.builders_out_of_work_at = self.builders.out_of_work_at;
        manager::dispatch(&mut self.factories, &mut ctx, event);
        manager::dispatch(&mut self.military, &mut ctx, event);
    }

    /// Work that runs every so many frames, each kind on its own frame of the cycle.
    fn periodic(&mut self, game: &mut dyn Game, frame: i32) {
        if schedule::ECONOMY_LOG.due_after_start(frame) {
            log_economy(game, frame);
        }
        if schedule::STATUS_LOG.due_after_start(frame) {
            self.log_status(game, frame);
        }
        if schedule::THREAT_REFRESH.due(frame) {
            self.threat.refresh(game, 32.0);
        }
        if schedule::ENEMY_REFRESH.due(frame) {
            self.world.refresh_enemies(game);
        }
        if schedule::OWN_REFRESH.due(frame) {
            self.world.refresh_own(game);
        }
        if schedule::COMMANDER_HOLD.due(frame) {
            if let Some(cmd) = self.world.commander {
                let held = self.military.holds_commander(frame);
                self.builders.hold(game, &self.world, cmd, held);
            }
        }
        if schedule::SAVE_POLL.due(frame) {
            self.tables.poll();
        }
        if self.settings.learning && schedule::SAVE.due(frame) && frame > store::SAVE_INTERVAL {
            let started = self.tables.start(self.snapshot(self.games));
            if !started {
                log::debug!("tables: the previous save is still running; this one is skipped");
            }
        }
    }

    fn enemies_near(&self, at: Pos, radius: f32) -> usize {
        self.world
            .enemies
            .values()
            .filter(|e| e.pos.distance_2d(at) < radius)
            .count()
    }

    /// One line a game minute: what we have, where the commander is, what the army does.
    fn log_status(&self, game: &dyn Game, frame: i32) {
        let count = |role| self.world.count_finished(role);
        let commander =
            self.world
                .commander
                .and_then(|c| game.unit(c))
                .map_or("dead".to_string(), |c| {
                    format!(
                        "hp {:.0}/{:.0} at {:.0} from base",
                        c.health,
                        c.max_health,
                        c.pos.distance_2d(self.world.base())
                    )
                });
        log::info!(
            "{}{frame}: builders {}, extractors {}, energy {}, factories {}, defences {}, combat {} ({} in groups {}), commander {commander}, enemies known {} ({} near base, {} of them buildings)",
            log_lines::STATUS_TAG,
            count(Role::MobileBuilder) + count(Role::Commander),
            count(Role::MetalExtractor),
            count(Role::EnergyProducer),
            count(Role::Factory),
            count(Role::Defence),
            count(Role::Combat),
            self.military.grouped(),
            self.military.group_count(),
            self.world.enemies.len(),
            self.enemies_near(self.world.base(), 1200.0),
            self.world
                .enemies
                .values()
                .filter(|e| {
                    e.pos.distance_2d(self.world.base()) < 1200.0 && self.world.is_building(e)
                })
                .count(),
        );
    }

    /// What this instance has learnt, counted as `games` games.
    fn snapshot(&self, games: u64) -> store::Snapshot {
        store::Snapshot::of(
            self.builders.table(),
            &self.builders.visits,
            games,
            self.military.selector().attack_table(),
        )
        .with_spread(self.builders.spread())
    }

    /// How the game ended for us: lost when the host says our team died (release reason 2) or the
    /// commander and every factory are gone; won when we saw an enemy commander destroyed (a game
    /// of commanders ends with it); else undecided.
    fn game_end(&self, reason: Option<i32>) -> builders::GameEnd {
        let gone = self.world.commander.is_none()
            && self.world.count_finished(Role::Factory) == 0
            && self.world.count_finished(Role::Commander) == 0;
        if reason == Some(RELEASE_TEAM_DIED) || gone {
            builders::GameEnd::Lost
        } else if self.world.enemy_commanders_destroyed > 0 {
            builders::GameEnd::Won
        } else {
            builders::GameEnd::Undecided
        }
    }

    /// The game ends (`reason`: the host's release reason, if it gave one): the builders learn
    /// how it ended, what was learnt is saved, and the summary is logged.
    fn release(mut self, game: &mut dyn Game, reason: Option<i32>) {
        self.tables.finish();
        let end = self.game_end(reason);
        let ended = self.builders.finish_game(game.frame(), end);
        log::info!("the game ends {end:?}; {ended} builder steps learn it");
        let built: u32 = self.factories.built.values().sum();
        log::info!(
            "{}frame {}, factories {}, extractors {}, units from factories {}, builder actions {:?} (extractor, energy, factory), defences {}, energy converters {}, factory assists {}, reclaims {}, attacks {} (last size {}), retreats {} (commander {}), recalls {}, sorties on our side {}, combat losses {:?} (forming: by units, by buildings; groups: by units, by buildings), learning updates {}, attack table episodes {}, idle builder-seconds {}, helping builder-seconds {}, idle factory-seconds {}",
            log_lines::SUMMARY_TAG,
            game.frame(),
            self.builders.factories_finished,
            self.extractors_built,
            built,
            &self.builders.actions_started[..3],
            self.builders.actions_started[BuildAction::Defence.index()],
            self.builders.converters_started,
            self.builders.assists,
            self.builders.reclaims,
            self.military.attacks_started,
            self.military.attack_size,
            self.military.retreats,
            self.military.commander_retreats,
            self.military.recalls,
            self.military.sorties,
            self.military.losses,
            self.builders.learner.update_count(),
            self.military
                .selector()
                .attack_table()
                .map_or(0, |l| l.episodes),
            self.builders.idle_frames / 30,
            self.builders.helping_frames / 30,
            self.factories.idle_seconds,
        );
        if self.settings.learning {
            let mine = self.snapshot(self.games + 1);
            self.tables.save_now(mine);
        }
    }
}

/// About sixteen threat cells along the longer side of the map.
fn cell_size(world: &World) -> f32 {
    (world.map.width.max(world.map.height) / 16.0).max(64.0)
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
        "{}{frame}: metal {}, energy {}",
        log_lines::ECONOMY_TAG,
        part(Resource::Metal),
        part(Resource::Energy)
    );
}

/// The AI's own time per game frame (all events of a frame summed), for the release report.
#[derive(Default)]
pub struct FrameCost {
    frame: Option<i32>,
    current: Duration,
    /// Microseconds per finished frame.
    per_frame: Vec<u32>,
}

impl FrameCost {
    pub fn add(&mut self, frame: i32, spent: Duration) {
        if self.frame != Some(frame) {
            if self.frame.is_some() {
                self.per_frame
                    .push(self.current.as_micros().min(u32::MAX as u128) as u32);
            }
            self.frame = Some(frame);
            self.current = Duration::ZERO;
        }
        self.current += spent;
    }

    /// Median, 99th percentile and maximum in microseconds, over the finished frames.
    pub fn stats(&self) -> Option<(u32, u32, u32, usize)> {
        if self.per_frame.is_empty() {
            return None;
        }
        let mut v = self.per_frame.clone();
        v.sort_unstable();
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        Some((at(0.5), at(0.99), v[v.len() - 1], v.len()))
    }

    pub fn summary(&self) -> String {
        match self.stats() {
            Some((median, p99, max, n)) => format!(
                "{}median {median} us, p99 {p99} us, max {max} us over {n} frames",
                log_lines::FRAME_COST_TAG
            ),
            None => format!("{}no frames", log_lines::FRAME_COST_TAG),
        }
    }
}

#[cfg(test)]
mod tests;
