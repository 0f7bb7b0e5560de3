//! Unit kinds of the attack scenarios. The numbers follow Balanced Annihilation's light units
//! (speeds in elmos per second, 30 frames a second); they are the simulator's, not read from a game.

use braiin_ai::ai::threat::ThreatWeapon;
use braiin_ai::game::WeaponDef;
use serde::{Deserialize, Serialize};

/// What a unit is: health, speed, sight and its weapon.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Kind {
    pub name: String,
    pub max_health: f32,
    /// Elmos per second; 0 for buildings and towers.
    pub speed: f32,
    /// How far it sees enemies to engage them, in elmos.
    pub sight: f32,
    pub weapon: Option<WeaponDef>,
}

impl Kind {
    fn new(name: &str, max_health: f32, speed: f32, sight: f32, weapon: Option<WeaponDef>) -> Self {
        Kind {
            name: name.into(),
            max_health,
            speed,
            sight,
            weapon,
        }
    }

    /// Its weapons as the threat map sees them.
    pub fn threat_weapons(&self) -> Vec<ThreatWeapon> {
        self.weapon.iter().map(ThreatWeapon::from_def).collect()
    }

    pub fn range(&self) -> f32 {
        self.weapon.as_ref().map_or(0.0, |w| w.range)
    }

    pub fn is_armed(&self) -> bool {
        self.weapon.is_some()
    }
}

fn weapon(name: &str, range: f32, damage: f32, reload_time: f32) -> Option<WeaponDef> {
    Some(WeaponDef {
        name: name.into(),
        range,
        damage,
        reload_time,
        ..WeaponDef::default()
    })
}

/// A light, fast raider kbot: 300 hp, 84 elmos/s, 25 dps at 180 elmos.
pub fn raider() -> Kind {
    Kind::new(
        "raider",
        300.0,
        84.0,
        500.0,
        weapon("light gun", 180.0, 10.0, 0.4),
    )
}

/// A slow assault kbot: 900 hp, 45 elmos/s, 45 dps at 300 elmos.
pub fn assault() -> Kind {
    Kind::new(
        "assault",
        900.0,
        45.0,
        500.0,
        weapon("heavy gun", 300.0, 45.0, 1.0),
    )
}

/// A light laser tower: 560 hp, immobile, 60 dps at 430 elmos.
pub fn tower() -> Kind {
    Kind::new(
        "tower",
        560.0,
        0.0,
        460.0,
        weapon("laser", 430.0, 75.0, 1.25),
    )
}

/// A metal extractor: 250 hp, unarmed, immobile.
pub fn extractor() -> Kind {
    Kind::new("extractor", 250.0, 0.0, 0.0, None)
}
