//! A small fake host for the AI's unit tests: records orders, lets the test place units and move time.
//! Nothing is simulated; the tests say what happens, the AI's reaction is what they check.

use crate::game::{
    Event, Feature, Game, GameError, MapInfo, Order, Pos, Resource, ResourceState, UnitDef,
    UnitDefId, UnitId, UnitInfo,
};
use std::collections::BTreeMap;

pub struct FakeGame {
    pub frame: i32,
    pub defs: Vec<UnitDef>,
    pub map: MapInfo,
    pub own: BTreeMap<UnitId, UnitInfo>,
    pub enemies: BTreeMap<UnitId, UnitInfo>,
    pub orders: Vec<(UnitId, Order)>,
    pub metal: ResourceState,
    pub energy: ResourceState,
    pub data_dir: Option<std::path::PathBuf>,
    pub install_dir: Option<std::path::PathBuf>,
    pub options: BTreeMap<String, String>,
    /// The game's name as the host reports it.
    pub name: String,
    /// The ground's height (negative under water); `None`: the host does not tell, and every
    /// site is buildable.
    pub heights: Option<fn(Pos) -> f32>,
    /// Types no site is ever found for (e.g. a geothermal plant on a map without vents).
    pub no_site: Vec<UnitDefId>,
    /// Features on the map (wrecks).
    pub features: Vec<Feature>,
    /// Site searches asked for, per type.
    pub site_searches: std::cell::RefCell<BTreeMap<UnitDefId, u32>>,
    next_id: UnitId,
}

impl FakeGame {
    pub fn new(defs: Vec<UnitDef>) -> Self {
        let full = ResourceState {
            current: 1000.0,
            income: 0.0,
            usage: 0.0,
            storage: 1000.0,
        };
        FakeGame {
            frame: 0,
            defs,
            map: MapInfo {
                width: 4096.0,
                height: 4096.0,
                metal_spots: vec![
                    Pos::new(900.0, 0.0, 900.0),
                    Pos::new(600.0, 0.0, 500.0),
                    Pos::new(3000.0, 0.0, 3000.0),
                ],
                start_pos: Pos::new(500.0, 0.0, 500.0),
                ..MapInfo::default()
            },
            own: BTreeMap::new(),
            enemies: BTreeMap::new(),
            orders: Vec::new(),
            metal: full,
            energy: full,
            data_dir: None,
            install_dir: None,
            options: BTreeMap::new(),
            name: "Fake Game".into(),
            heights: None,
            no_site: Vec::new(),
            features: Vec::new(),
            site_searches: Default::default(),
            next_id: 1,
        }
    }

    /// Place a finished unit of ours (or of the enemy, `team` 1) and return its id.
    pub fn spawn(&mut self, def: i32, pos: Pos, team: i32) -> UnitId {
        let id = self.next_id;
        self.next_id += 1;
        let hp = self.defs[(def - 1) as usize].max_health;
        let info = UnitInfo {
            id,
            def: Some(UnitDefId(def)),
            pos,
            health: hp,
            max_health: hp,
            build_progress: 1.0,
            team,
        };
        if team == 0 {
            self.own.insert(id, info);
        } else {
            self.enemies.insert(id, info);
        }
        id
    }

    /// Advance to `frame`, feeding the AI one Update per frame.
    pub fn run_to(&mut self, ai: &mut super::Ai, frame: i32) {
        while self.frame < frame {
            self.frame += 1;
            let f = self.frame;
            ai.handle_event(self, &Event::Update { frame: f });
        }
    }

    pub fn build_orders(&self) -> Vec<(UnitId, UnitDefId, Pos)> {
        self.orders
            .iter()
            .filter_map(|(u, o)| match o {
                Order::Build { def, pos, .. } => Some((*u, *def, *pos)),
                _ => None,
            })
            .collect()
    }
}

impl Game for FakeGame {
    fn frame(&self) -> i32 {
        self.frame
    }
    fn team(&self) -> i32 {
        0
    }
    fn game_name(&self) -> String {
        self.name.clone()
    }
    fn economy(&self, resource: Resource) -> Result<ResourceState, GameError> {
        Ok(match resource {
            Resource::Metal => self.metal,
            Resource::Energy => self.energy,
        })
    }
    fn unit_defs(&self) -> Vec<UnitDef> {
        self.defs.clone()
    }
    fn map(&self) -> MapInfo {
        self.map.clone()
    }
    fn own_units(&self) -> Vec<UnitInfo> {
        self.own.values().cloned().collect()
    }
    fn enemy_units(&self) -> Vec<UnitInfo> {
        self.enemies.values().cloned().collect()
    }
    fn unit(&self, id: UnitId) -> Option<UnitInfo> {
        self.own.get(&id).or_else(|| self.enemies.get(&id)).cloned()
    }
    fn elevation(&self, pos: Pos) -> Option<f32> {
        self.heights.map(|h| h(pos))
    }
    fn metal_features(&self, centre: Pos, radius: f32) -> Vec<Feature> {
        self.features
            .iter()
            .filter(|f| f.pos.distance_2d(centre) <= radius)
            .copied()
            .collect()
    }
    /// `near` itself if the type fits the water depth there, else the nearest point on rings of 64
    /// elmos within `radius` that it fits, as the engine's search would.
    fn find_build_site(&self, def: UnitDefId, near: Pos, radius: f32) -> Option<Pos> {
        *self.site_searches.borrow_mut().entry(def).or_insert(0) += 1;
        if self.no_site.contains(&def) {
            return None;
        }
        let Some(height) = self.heights else {
            return Some(near);
        };
        let d = self.defs.iter().find(|d| d.id == def)?;
        let fits = |p: Pos| d.fits_depth(-height(p));
        if fits(near) {
            return Some(near);
        }
        let mut r = 64.0;
        while r <= radius {
            let found = (0..16)
                .map(|i| {
                    let a = i as f32 * std::f32::consts::PI / 8.0;
                    Pos::new(near.x + r * a.cos(), near.y, near.z + r * a.sin())
                })
                .find(|&p| fits(p));
            if found.is_some() {
                return found;
            }
            r += 64.0;
        }
        None
    }
    fn order(&mut self, unit: UnitId, order: Order) -> Result<(), GameError> {
        if !self.own.contains_key(&unit) {
            return Err(GameError::UnknownUnit(unit));
        }
        self.orders.push((unit, order));
        Ok(())
    }
    fn say(&mut self, _text: &str) {}
    fn data_dir(&self) -> Option<std::path::PathBuf> {
        self.data_dir.clone()
    }
    fn install_dir(&self) -> Option<std::path::PathBuf> {
        self.install_dir.clone()
    }
    fn option(&self, key: &str) -> Option<String> {
        self.options.get(key).cloned()
    }
}
