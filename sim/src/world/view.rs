//! One team's window on the world: the [`Game`] interface, exactly what an AI sees in the engine.

use super::state::State;
use braiin_ai::game::{
    Game, GameError, MapInfo, Order, Pos, Resource, ResourceState, UnitDef, UnitDefId, UnitId,
    UnitInfo,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The world as one team sees it.
pub struct TeamView<'a> {
    pub(super) state: &'a mut State,
    pub(super) team: i32,
    pub(super) game_name: &'a str,
    pub(super) data_dir: Option<&'a Path>,
    pub(super) install_dir: Option<&'a Path>,
    pub(super) options: &'a BTreeMap<String, String>,
}

impl Game for TeamView<'_> {
    fn frame(&self) -> i32 {
        self.state.frame
    }

    fn team(&self) -> i32 {
        self.team
    }

    fn game_name(&self) -> String {
        self.game_name.to_string()
    }

    fn economy(&self, resource: Resource) -> Result<ResourceState, GameError> {
        let team = self
            .state
            .teams
            .get(self.team as usize)
            .ok_or_else(|| GameError::CallFailed(format!("no team {}", self.team)))?;
        Ok(team.economy.resource_state(resource))
    }

    fn unit_defs(&self) -> Vec<UnitDef> {
        self.state.types.defs()
    }

    fn map(&self) -> MapInfo {
        let map = &self.state.map;
        MapInfo {
            width: map.width,
            height: map.height,
            metal_spots: map.metal_spots.iter().map(|s| s.pos).collect(),
            start_pos: self
                .state
                .teams
                .get(self.team as usize)
                .map_or(Pos::default(), |t| t.start),
            min_wind: map.min_wind,
            max_wind: map.max_wind,
            tidal_strength: map.tidal_strength,
            geo_vents: map.geo_vents.clone(),
            spot_yields: map
                .metal_spots
                .iter()
                .map(|s| s.metal / crate::world::map::STANDARD_EXTRACTION)
                .collect(),
        }
    }

    fn current_wind(&self) -> Option<f32> {
        Some(self.state.wind)
    }

    fn elevation(&self, pos: Pos) -> Option<f32> {
        let map = &self.state.map;
        (pos.x.is_finite() && pos.z.is_finite()).then(|| map.height_at(pos.x, pos.z))
    }

    fn own_units(&self) -> Vec<UnitInfo> {
        self.state
            .live_units()
            .filter(|u| u.team == self.team)
            .map(|u| self.state.info(u))
            .collect()
    }

    fn enemy_units(&self) -> Vec<UnitInfo> {
        self.state
            .live_units()
            .filter(|u| u.team != self.team && self.state.visible_to(self.team, u.id))
            .map(|u| self.state.info(u))
            .collect()
    }

    fn unit(&self, id: UnitId) -> Option<UnitInfo> {
        let u = self.state.unit(id)?;
        (u.team == self.team || self.state.visible_to(self.team, id)).then(|| self.state.info(u))
    }

    fn find_build_site(&self, def: UnitDefId, near: Pos, radius: f32) -> Option<Pos> {
        self.state.find_build_site(def, near, radius)
    }

    fn order(&mut self, unit: UnitId, order: Order) -> Result<(), GameError> {
        self.state.give_order(self.team, unit, order)
    }

    fn spawn_unit(&mut self, def: UnitDefId, at: Pos) -> Result<UnitId, GameError> {
        self.state.place(self.team, def, at)
    }

    fn say(&mut self, text: &str) {
        log::info!("team {} says: {}", self.team, text);
    }

    fn data_dir(&self) -> Option<PathBuf> {
        self.data_dir.map(Path::to_path_buf)
    }

    fn install_dir(&self) -> Option<PathBuf> {
        self.install_dir.map(Path::to_path_buf)
    }

    fn option(&self, key: &str) -> Option<String> {
        self.options.get(key).cloned()
    }
}
