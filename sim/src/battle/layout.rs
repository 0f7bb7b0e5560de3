//! Attack scenarios: where our group, our base, the enemy's resource buildings, guards and patrols
//! are. The randomised generator makes the training layouts; [`figure_5_7`] and [`figure_5_8`] are
//! the thesis' two test scenarios.

use super::units::{assault, extractor, raider, tower, Kind};
use braiin_ai::ai::attack::{cluster_buildings, AttackGroup, AttackTarget, BuildingGroup};
use braiin_ai::ai::threat::{Side, ThreatConfig, ThreatMap};
use braiin_ai::game::{Pos, UnitId};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Buildings closer than this belong to one group (the clustering's link distance).
pub const LINK_DISTANCE: f32 = 400.0;

/// Threat cells of the scenarios, in elmos (32 × 32 cells on the 8192-elmo maps).
pub const THREAT_CELL: f32 = 256.0;

/// Which side a unit fights for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BattleSide {
    Us,
    Them,
}

/// What a unit does in a fight.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum BattleRole {
    /// Ours: the attack group.
    Attacker,
    /// Ours: stays at the base.
    Defender,
    /// Theirs: a resource building of the group with this index in [`Layout::buildings`].
    Building { group: usize },
    /// Theirs: fights what comes within its sight, but never strays more than `leash` from `home`.
    Guard { home: Pos, leash: f32 },
    /// Theirs: stands near our base (known to our threat map).
    Besieger,
    /// Theirs: walks `route` in a loop and fights what it meets; unknown to our threat map.
    Patrol { route: Vec<Pos> },
}

/// A unit of a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Placed {
    pub id: UnitId,
    pub team: BattleSide,
    pub kind: Kind,
    pub pos: Pos,
    pub role: BattleRole,
}

impl Placed {
    /// Known to our threat map: everything but patrols.
    pub fn is_known(&self) -> bool {
        !matches!(self.role, BattleRole::Patrol { .. })
    }
}

/// One attack scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    pub name: String,
    /// Map size in elmos.
    pub width: f32,
    pub height: f32,
    /// Our start location.
    pub start: Pos,
    /// Names of the building groups as laid out (e.g. "top left"), by group index.
    pub group_names: Vec<String>,
    pub units: Vec<Placed>,
}

impl Layout {
    /// An empty layout.
    pub fn new(name: &str, width: f32, height: f32, start: Pos) -> Self {
        Layout {
            name: name.into(),
            width,
            height,
            start,
            group_names: Vec::new(),
            units: Vec::new(),
        }
    }

    /// Add one unit (positions are clamped to the map); ids count from 1.
    pub fn add(&mut self, team: BattleSide, kind: Kind, pos: Pos, role: BattleRole) {
        let pos = Pos::new(
            pos.x.clamp(0.0, self.width),
            0.0,
            pos.z.clamp(0.0, self.height),
        );
        let id = self.units.len() as UnitId + 1;
        self.units.push(Placed {
            id,
            team,
            kind,
            pos,
            role,
        });
    }

    /// A group of resource buildings around `centre`, laid out on a small ring.
    pub fn add_buildings(&mut self, name: &str, centre: Pos, count: usize) {
        let group = self.group_names.len();
        self.group_names.push(name.into());
        for k in 0..count {
            let pos = if count == 1 {
                centre
            } else {
                let a = k as f32 / count as f32 * std::f32::consts::TAU;
                let r = 60.0 + 15.0 * count as f32;
                Pos::new(centre.x + r * a.cos(), 0.0, centre.z + r * a.sin())
            };
            self.add(
                BattleSide::Them,
                extractor(),
                pos,
                BattleRole::Building { group },
            );
        }
    }

    /// Towers guarding `centre`, on a ring of 110 elmos.
    pub fn add_towers(&mut self, centre: Pos, count: usize) {
        for k in 0..count {
            let a = k as f32 / count.max(1) as f32 * std::f32::consts::TAU + 0.4;
            let pos = Pos::new(centre.x + 110.0 * a.cos(), 0.0, centre.z + 110.0 * a.sin());
            self.add(
                BattleSide::Them,
                tower(),
                pos,
                BattleRole::Guard {
                    home: pos,
                    leash: 0.0,
                },
            );
        }
    }

    /// A squad in a tight spiral around `centre`, all with `role` (guards get their own homes).
    pub fn add_squad(&mut self, team: BattleSide, kinds: &[Kind], centre: Pos, role: &BattleRole) {
        for (k, kind) in kinds.iter().enumerate() {
            let a = k as f32 * 2.4;
            let r = 40.0 * (k as f32).sqrt();
            let pos = Pos::new(centre.x + r * a.cos(), 0.0, centre.z + r * a.sin());
            let role = match role {
                BattleRole::Guard { leash, .. } => BattleRole::Guard {
                    home: pos,
                    leash: *leash,
                },
                other => other.clone(),
            };
            self.add(team, kind.clone(), pos, role);
        }
    }

    /// Our attack group's units.
    pub fn attackers(&self) -> impl Iterator<Item = &Placed> {
        self.units.iter().filter(|u| u.role == BattleRole::Attacker)
    }

    /// The attack group as the decisions see it: ids, centre and the slowest member's speed.
    pub fn attack_group(&self) -> (Vec<UnitId>, Pos, f32) {
        let members: Vec<&Placed> = self.attackers().collect();
        let n = members.len().max(1) as f32;
        let (x, z) = members
            .iter()
            .fold((0.0, 0.0), |(x, z), u| (x + u.pos.x, z + u.pos.z));
        let speed = members
            .iter()
            .map(|u| u.kind.speed)
            .fold(f32::INFINITY, f32::min);
        let speed = if speed.is_finite() { speed } else { 0.0 };
        (
            members.iter().map(|u| u.id).collect(),
            Pos::new(x / n, 0.0, z / n),
            speed,
        )
    }

    /// The enemy resource buildings, grouped by proximity as the AI groups them.
    pub fn candidate_groups(&self) -> Vec<BuildingGroup> {
        let buildings: Vec<AttackTarget> = self
            .units
            .iter()
            .filter(|u| matches!(u.role, BattleRole::Building { .. }))
            .map(|u| AttackTarget {
                id: u.id,
                pos: u.pos,
            })
            .collect();
        cluster_buildings(&buildings, LINK_DISTANCE)
    }

    /// The name of a candidate group: the laid-out group of its first member.
    pub fn group_name(&self, group: &BuildingGroup) -> String {
        let first = group.members.first().map(|m| m.id);
        self.units
            .iter()
            .find(|u| Some(u.id) == first)
            .and_then(|u| match u.role {
                BattleRole::Building { group } => self.group_names.get(group).cloned(),
                _ => None,
            })
            .unwrap_or_default()
    }

    /// The threat map our side has at the decision: every known armed unit (not the patrols).
    pub fn threat_map(&self) -> ThreatMap {
        let cols = (self.width / THREAT_CELL).round().max(1.0) as usize;
        let rows = (self.height / THREAT_CELL).round().max(1.0) as usize;
        let mut map = ThreatMap::new(self.width, self.height, cols, rows, ThreatConfig::default())
            .expect("layouts have positive sizes");
        for u in self.units.iter().filter(|u| u.is_known()) {
            let side = match u.team {
                BattleSide::Us => Side::Own,
                BattleSide::Them => Side::Enemy,
            };
            map.set_unit(u.id, side, u.pos, &u.kind.threat_weapons())
                .expect("layout positions and weapons are finite");
        }
        map
    }

    /// Borrowing view for [`braiin_ai::ai::attack::AttackStateSpace::features`].
    pub fn with_attack_group<T>(&self, f: impl FnOnce(&AttackGroup) -> T) -> T {
        let (units, pos, speed) = self.attack_group();
        f(&AttackGroup {
            units: &units,
            pos,
            speed,
        })
    }
}

fn at(x: f32, z: f32) -> Pos {
    Pos::new(x, 0.0, z)
}

/// Six raiders around `centre`.
fn raider_group(layout: &mut Layout, centre: Pos) {
    let kinds = vec![raider(); 6];
    layout.add_squad(BattleSide::Us, &kinds, centre, &BattleRole::Attacker);
}

/// One patrol of three raiders walking a loop through the map's middle band.
fn standard_patrol(layout: &mut Layout) {
    let route = vec![
        at(1500.0, 4096.0),
        at(4096.0, 1500.0),
        at(6700.0, 4096.0),
        at(4096.0, 6700.0),
    ];
    let kinds = vec![raider(); 3];
    layout.add_squad(
        BattleSide::Them,
        &kinds,
        route[0],
        &BattleRole::Patrol {
            route: route.clone(),
        },
    );
}

/// Fig. 5.7: three building groups of different sizes around our group, the top-left one (1
/// building) in an area without threat, the top-right (3) and bottom-left (2) ones guarded by
/// towers. Our base is far in the bottom-right corner.
pub fn figure_5_7() -> Layout {
    let mut l = Layout::new("Fig. 5.7", 8192.0, 8192.0, at(7600.0, 7600.0));
    raider_group(&mut l, at(4096.0, 4096.0));
    l.add_buildings("top left", at(2500.0, 2500.0), 1);
    l.add_buildings("top right", at(5700.0, 2500.0), 3);
    l.add_towers(at(5700.0, 2500.0), 2);
    l.add_buildings("bottom left", at(2500.0, 5700.0), 2);
    l.add_towers(at(2500.0, 5700.0), 2);
    standard_patrol(&mut l);
    l
}

/// Fig. 5.8: no threat at any group; one building near to the top right, a large group near to the
/// bottom left, a large group far away to the top left.
pub fn figure_5_8() -> Layout {
    let mut l = Layout::new("Fig. 5.8", 8192.0, 8192.0, at(7600.0, 7600.0));
    raider_group(&mut l, at(4096.0, 4096.0));
    l.add_buildings("top right", at(4900.0, 3300.0), 1);
    l.add_buildings("top left", at(900.0, 900.0), 4);
    l.add_buildings("bottom left", at(3300.0, 4900.0), 4);
    standard_patrol(&mut l);
    l
}

/// A random training layout on an 8192-elmo map: 2-5 building groups of 1-5 buildings, about
/// half of them guarded (towers, or a squad on a leash), 0-2 patrols walking random loops, an attack
/// group of fast raiders, slow assault units or both, and sometimes towers at our base or enemies
/// besieging it.
pub fn random_layout<R: Rng + ?Sized>(rng: &mut R) -> Layout {
    let (w, h) = (8192.0, 8192.0);
    let corner = |rng: &mut R| {
        let x = if rng.random_bool(0.5) {
            600.0
        } else {
            w - 600.0
        };
        let z = if rng.random_bool(0.5) {
            600.0
        } else {
            h - 600.0
        };
        at(x, z)
    };
    let start = corner(rng);
    let mut l = Layout::new("random", w, h, start);

    let group_at = at(
        rng.random_range(1500.0..w - 1500.0),
        rng.random_range(1500.0..h - 1500.0),
    );
    let kinds: Vec<Kind> = match rng.random_range(0..20) {
        0..=11 => vec![raider(); rng.random_range(4..=8)],
        12..=16 => vec![assault(); rng.random_range(2..=4)],
        _ => {
            let mut k = vec![raider(); rng.random_range(2..=4)];
            k.extend(vec![assault(); rng.random_range(1..=2)]);
            k
        }
    };
    l.add_squad(BattleSide::Us, &kinds, group_at, &BattleRole::Attacker);

    if rng.random_bool(0.5) {
        let towers = rng.random_range(1..=2);
        for k in 0..towers {
            let pos = at(start.x + 150.0 * k as f32, start.z);
            l.add(BattleSide::Us, tower(), pos, BattleRole::Defender);
        }
    }
    if rng.random_bool(0.2) {
        let kinds = vec![raider(); rng.random_range(2..=4)];
        let near = at(
            start.x + rng.random_range(-200.0..200.0),
            start.z + rng.random_range(-200.0..200.0),
        );
        l.add_squad(BattleSide::Them, &kinds, near, &BattleRole::Besieger);
    }

    let groups = rng.random_range(2..=5);
    let mut centres: Vec<Pos> = Vec::new();
    while centres.len() < groups {
        let c = at(
            rng.random_range(300.0..w - 300.0),
            rng.random_range(300.0..h - 300.0),
        );
        let apart = centres.iter().all(|o| o.distance_2d(c) > 1100.0);
        if apart && c.distance_2d(group_at) > 700.0 && c.distance_2d(start) > 1200.0 {
            centres.push(c);
        }
    }
    for (k, &c) in centres.iter().enumerate() {
        let size = match rng.random_range(0..20) {
            0..=5 => 1,
            6..=10 => 2,
            11..=14 => 3,
            15..=17 => 4,
            _ => 5,
        };
        l.add_buildings(&format!("group {}", k + 1), c, size);
        if rng.random_bool(0.45) {
            if rng.random_bool(0.55) {
                l.add_towers(c, rng.random_range(1..=3));
            } else {
                let kinds = if rng.random_bool(0.6) {
                    vec![raider(); rng.random_range(2..=5)]
                } else {
                    vec![assault(); rng.random_range(1..=3)]
                };
                let role = BattleRole::Guard {
                    home: c,
                    leash: 600.0,
                };
                l.add_squad(BattleSide::Them, &kinds, at(c.x + 150.0, c.z), &role);
            }
        }
    }

    for _ in 0..rng.random_range(0..=2) {
        let route: Vec<Pos> = (0..rng.random_range(3..=4))
            .map(|_| {
                at(
                    rng.random_range(500.0..w - 500.0),
                    rng.random_range(500.0..h - 500.0),
                )
            })
            .collect();
        let kinds = vec![raider(); rng.random_range(2..=4)];
        l.add_squad(
            BattleSide::Them,
            &kinds,
            route[0],
            &BattleRole::Patrol {
                route: route.clone(),
            },
        );
    }
    l
}
