//! Helpers shared by the world tests: a recording player and unit placement.

#![allow(dead_code, unused_imports)]

pub use braiin_ai::game::{Event, Game, GameError, Order, Pos, UnitDefId, UnitId};
pub use braiin_sim::world::{
    play, Player, PlayerKind, Seat, Simulation, WorldConfig, FRAMES_PER_SECOND,
};
pub use std::cell::RefCell;
pub use std::rc::Rc;

/// Every event a team received, with the frame it came in.
pub type Log = Rc<RefCell<Vec<(i32, Event)>>>;

/// Records its events; does nothing else.
pub struct Recorder(Log);

impl Player for Recorder {
    fn name(&self) -> String {
        "recorder".to_string()
    }

    fn handle_event(&mut self, game: &mut dyn Game, event: &Event) {
        self.0.borrow_mut().push((game.frame(), event.clone()));
    }
}

pub fn recorded() -> (Log, Seat) {
    let log: Log = Rc::default();
    (log.clone(), Seat::new(Box::new(Recorder(log))))
}

/// A duel between two recorders.
pub fn recorded_world() -> (Simulation, Log, Log) {
    let (a, pa) = recorded();
    let (b, pb) = recorded();
    let world = Simulation::new(WorldConfig::duel(1, pa, pb)).expect("valid config");
    (world, a, b)
}

/// A duel between two recorders one frame in: the start units exist and the AIs have had their
/// first events.
pub fn started_duel() -> (Simulation, Log, Log) {
    let (mut world, a, b) = recorded_world();
    world.step();
    (world, a, b)
}

/// A duel between two recorders one frame in, with a finished kbot lab of team 0 near its start:
/// the world, team 0's log, the light kbot's type and the lab.
pub fn world_with_a_lab() -> (Simulation, Log, UnitDefId, UnitId) {
    let (mut world, log, _) = started_duel();
    let kbot_def = def(&world, "lightkbot");
    let lab = place_near_start(&mut world, 0, "kbotlab");
    (world, log, kbot_def, lab)
}

/// `d` elmos from `p` towards the map's centre (stays on the map from any start position).
pub fn toward_centre(world: &Simulation, p: Pos, d: f32) -> Pos {
    let (cx, cz) = (world.map().width / 2.0, world.map().height / 2.0);
    let len = ((cx - p.x).powi(2) + (cz - p.z).powi(2)).sqrt();
    Pos::new(p.x + (cx - p.x) / len * d, p.y, p.z + (cz - p.z) / len * d)
}

pub fn shifted(p: Pos, dx: f32, dz: f32) -> Pos {
    Pos::new(p.x + dx, p.y, p.z + dz)
}

/// Places a finished building of `team` on a free site near its start.
pub fn place_near_start(world: &mut Simulation, team: i32, name: &str) -> UnitId {
    let def = def(world, name);
    let start = world.map().start_positions[team as usize];
    let site = world
        .view(team)
        .find_build_site(def, start, 800.0)
        .expect(name);
    world.place_unit(team, def, site).expect(name)
}

/// The order to build `def` at `pos`, facing south.
pub fn build_order(def: UnitDefId, pos: Pos) -> Order {
    Order::Build {
        def,
        pos,
        facing: 0,
    }
}

/// Orders `unit` of `team` to build `def` at `pos` (facing 0); the order must be accepted.
pub fn order_build(world: &mut Simulation, team: i32, unit: UnitId, def: UnitDefId, pos: Pos) {
    world.view(team).order(unit, build_order(def, pos)).unwrap();
}

pub fn def(world: &Simulation, name: &str) -> UnitDefId {
    world.unit_types().by_name(name).expect(name).def.id
}

/// The units started by a builder (by `builder` when given), with the frames they were created in.
pub fn built(log: &Log, builder: Option<UnitId>) -> Vec<(i32, UnitId)> {
    log.borrow()
        .iter()
        .filter_map(|(f, e)| match e {
            Event::UnitCreated {
                unit,
                builder: Some(b),
            } if builder.map_or(true, |wanted| wanted == *b) => Some((*f, *unit)),
            _ => None,
        })
        .collect()
}

pub fn frame_of(log: &Log, wanted: &Event) -> Option<i32> {
    log.borrow()
        .iter()
        .find(|(_, e)| e == wanted)
        .map(|(f, _)| *f)
}

/// The frame of the last `wanted` event in `log`.
pub fn last_frame_of(log: &Log, wanted: &Event) -> Option<i32> {
    log.borrow()
        .iter()
        .rev()
        .find(|(_, e)| e == wanted)
        .map(|(f, _)| *f)
}
