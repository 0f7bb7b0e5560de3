//! The combat scenario: each team's units are placed facing the other team's across the map's
//! centre and fight until one side is gone. `braiin fidelity --combat` plays it in the engine and
//! in the simulator's world alike, to compare their fights (the AI plays it with the `script`
//! option `combat`; its units come from the `combat_units` option).

use crate::game::{Event, Game, Order, Pos, UnitDef, UnitId};
use crate::Player;
use std::collections::BTreeSet;

/// The AIOptions key listing the units to place: `DEF:COUNT[,DEF:COUNT...]` (def names).
pub const OPTION_COMBAT_UNITS: &str = "combat_units";

/// Elmos from the map's centre to each group's front row: the groups start this far twice apart,
/// out of the range of the usual tech-1 weapons.
pub const HALF_GAP: f32 = 400.0;

/// Units side by side in one row of a group.
const ROW_LENGTH: usize = 8;

/// The frame the units are placed at (the engine's first frames set the game up).
pub const PLACE_FRAME: i32 = 30;

/// Frames between two looks for idle units.
const ORDER_INTERVAL: i32 = 30;

/// Enemies farther than this from the centre (the commanders at their starts) are left alone.
pub const FIGHT_RADIUS: f32 = 1500.0;

/// A list of `(def name, count)` from the option's text; an entry that does not parse is an error.
pub fn parse_units(text: &str) -> Result<Vec<(String, u32)>, String> {
    text.split(',')
        .map(str::trim)
        .filter(|e| !e.is_empty())
        .map(|entry| {
            let (name, count) = entry
                .split_once(':')
                .ok_or_else(|| format!("'{entry}' is not DEF:COUNT"))?;
            let count: u32 = count
                .trim()
                .parse()
                .map_err(|_| format!("'{entry}': the count is not a number"))?;
            if count == 0 || count > 200 {
                return Err(format!("'{entry}': the count must be 1 to 200"));
            }
            Ok((name.trim().to_string(), count))
        })
        .collect()
}

/// Where each team's group stands: even teams west of the centre, odd ones east, so both hosts
/// place them alike whatever the start positions.
pub fn group_centre(width: f32, height: f32, team: i32) -> Pos {
    let side = if team % 2 == 0 { -1.0 } else { 1.0 };
    Pos::new(width / 2.0 + side * HALF_GAP, 0.0, height / 2.0)
}

/// The `n`th unit's place in a group at `centre` facing the map's centre (rows of
/// [`ROW_LENGTH`] across, later rows farther back), `spacing` elmos apart.
pub fn formation(centre: Pos, map_centre_x: f32, n: usize, spacing: f32) -> Pos {
    let back = if centre.x < map_centre_x { -1.0 } else { 1.0 };
    let row = (n / ROW_LENGTH) as f32;
    let column = (n % ROW_LENGTH) as f32 - (ROW_LENGTH as f32 - 1.0) / 2.0;
    Pos::new(
        centre.x + back * row * spacing,
        0.0,
        centre.z + column * spacing,
    )
}

/// The scenario as one team plays it.
#[derive(Clone, Debug, Default)]
pub struct CombatScript {
    units: Vec<(String, u32)>,
    placed: bool,
    ours: BTreeSet<UnitId>,
    /// Ours that went idle since the last look.
    idle: BTreeSet<UnitId>,
    /// Where the other group stands (what ours fight towards first).
    enemy_centre: Pos,
    map_centre: Pos,
}

impl CombatScript {
    /// The script for the option's text; an error if it does not parse or lists nothing.
    pub fn new(units_text: &str) -> Result<Self, String> {
        let units = parse_units(units_text)?;
        if units.is_empty() {
            return Err(format!("option {OPTION_COMBAT_UNITS} lists no units"));
        }
        Ok(CombatScript {
            units,
            ..CombatScript::default()
        })
    }

    fn place(&mut self, game: &mut dyn Game) {
        self.placed = true;
        let map = game.map();
        let team = game.team();
        let centre = group_centre(map.width, map.height, team);
        self.enemy_centre = group_centre(map.width, map.height, team + 1);
        self.map_centre = Pos::new(map.width / 2.0, 0.0, map.height / 2.0);
        let defs = game.unit_defs();
        let listed: Vec<(&UnitDef, u32)> = self
            .units
            .iter()
            .filter_map(|(name, count)| {
                let def = defs.iter().find(|d| &d.name == name);
                if def.is_none() {
                    log::warn!("combat: no unit def named '{name}'; not placed");
                }
                def.map(|d| (d, *count))
            })
            .collect();
        // One spacing for the whole group, room for the largest footprint (in squares of 8 elmos)
        // and a gap.
        let spacing = listed
            .iter()
            .map(|(d, _)| d.footprint.0.max(d.footprint.1) as f32 * 8.0 + 24.0)
            .fold(40.0, f32::max);
        let mut n = 0;
        let mut placed = 0;
        for (def, count) in listed {
            for _ in 0..count {
                let at = formation(centre, self.map_centre.x, n, spacing);
                n += 1;
                match game.spawn_unit(def.id, at) {
                    Ok(id) => {
                        self.ours.insert(id);
                        placed += 1;
                    }
                    Err(e) => log::warn!("combat: cannot place {}: {e}", def.name),
                }
            }
        }
        log::info!(
            "combat: placed {placed} units at ({:.0}, {:.0})",
            centre.x,
            centre.z
        );
        let target = self.enemy_centre;
        for &id in &self.ours {
            let _ = game.order(id, Order::Fight(target));
        }
    }

    /// Idle units of ours go after the nearest enemy near the centre.
    fn send_idle(&mut self, game: &mut dyn Game, idle: &[UnitId]) {
        let enemies: Vec<Pos> = game
            .enemy_units()
            .into_iter()
            .filter(|e| e.pos.distance_2d(self.map_centre) <= FIGHT_RADIUS)
            .map(|e| e.pos)
            .collect();
        for &id in idle {
            let Some(unit) = game.unit(id) else { continue };
            let nearest = enemies
                .iter()
                .copied()
                .min_by(|a, b| a.distance_2d(unit.pos).total_cmp(&b.distance_2d(unit.pos)));
            match nearest {
                Some(target) => {
                    let _ = game.order(id, Order::Fight(target));
                }
                // none seen: look again later
                None => {
                    self.idle.insert(id);
                }
            }
        }
    }
}

impl Player for CombatScript {
    fn name(&self) -> String {
        "combat".to_string()
    }

    fn handle_event(&mut self, game: &mut dyn Game, event: &Event) {
        match *event {
            Event::Update { frame } if !self.placed && frame >= PLACE_FRAME => self.place(game),
            Event::Update { frame }
                if self.placed && frame % ORDER_INTERVAL == 0 && !self.idle.is_empty() =>
            {
                let idle: Vec<UnitId> = std::mem::take(&mut self.idle).into_iter().collect();
                self.send_idle(game, &idle);
            }
            Event::UnitIdle { unit } if self.ours.contains(&unit) => {
                self.idle.insert(unit);
            }
            Event::UnitDestroyed { unit, .. } => {
                self.ours.remove(&unit);
                self.idle.remove(&unit);
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_units_option_parses_and_bad_entries_are_errors() {
        assert_eq!(
            parse_units("armpw:12, armrock:4").unwrap(),
            vec![("armpw".to_string(), 12), ("armrock".to_string(), 4)]
        );
        assert!(parse_units("armpw").is_err());
        assert!(parse_units("armpw:x").is_err());
        assert!(parse_units("armpw:0").is_err());
        assert!(CombatScript::new(" ").is_err());
    }

    #[test]
    fn the_groups_face_each_other_across_the_centre() {
        let (west, east) = (
            group_centre(4096.0, 4096.0, 0),
            group_centre(4096.0, 4096.0, 1),
        );
        assert_eq!(west.x, 2048.0 - HALF_GAP);
        assert_eq!(east.x, 2048.0 + HALF_GAP);
        // the second row stands behind the first, away from the centre
        let front = formation(west, 2048.0, 0, 40.0);
        let back = formation(west, 2048.0, ROW_LENGTH, 40.0);
        assert!(back.x < front.x);
        assert_eq!(front.z, back.z);
        let back_east = formation(east, 2048.0, ROW_LENGTH, 40.0);
        assert!(back_east.x > east.x);
    }
}
