//! The simulator's unit types are the real test game's: every number the world uses is checked
//! against the game's Lua unit and weapon files, so the two cannot drift apart.

use braiin_sim::world::UnitTable;
use std::collections::BTreeMap;

const UNITS_LUA: &str = include_str!("../../crates/harness/content/game/units/tier1.lua");
const WEAPONS_LUA: &str = include_str!("../../crates/harness/content/game/weapons/tier1.lua");

/// One unit of the Lua file: its kind (`mobile` or `building`), size and `key = value` fields.
struct LuaUnit {
    kind: String,
    size: Option<i32>,
    fields: BTreeMap<String, String>,
}

impl LuaUnit {
    fn number(&self, key: &str) -> Option<f32> {
        self.fields.get(key).and_then(|v| v.parse().ok())
    }

    fn flag(&self, key: &str) -> bool {
        self.fields.get(key).is_some_and(|v| v == "true")
    }
}

/// Reads the unit table of the game's Lua file: top-level entries `  name = mobile({` or
/// `  name = building({`, closed by `  })` or `  }, size),`.
fn lua_units() -> BTreeMap<String, LuaUnit> {
    let mut units = BTreeMap::new();
    let mut current: Option<(String, LuaUnit)> = None;
    for line in UNITS_LUA.lines() {
        if let Some((name, kind)) = line
            .strip_prefix("  ")
            .filter(|l| !l.starts_with(' '))
            .and_then(|l| l.split_once(" = "))
            .and_then(|(n, rest)| rest.split_once("({").map(|(k, _)| (n, k)))
        {
            current = Some((
                name.to_string(),
                LuaUnit {
                    kind: kind.to_string(),
                    size: None,
                    fields: BTreeMap::new(),
                },
            ));
        } else if let Some(rest) = line.strip_prefix("  }") {
            if let Some((name, mut unit)) = current.take() {
                unit.size = rest
                    .trim_start_matches(',')
                    .trim()
                    .trim_end_matches("),")
                    .trim()
                    .parse()
                    .ok();
                units.insert(name, unit);
            }
        } else if let Some((_, unit)) = current.as_mut() {
            if let Some((key, value)) = line.trim().split_once(" = ") {
                let value = value.trim_end_matches(',').trim().trim_matches('"');
                unit.fields.insert(key.to_string(), value.to_string());
            }
        }
    }
    units
}

/// The weapons: `name = beam(range, reload, damage, "description"),`.
fn lua_weapons() -> BTreeMap<String, (f32, f32, f32)> {
    WEAPONS_LUA
        .lines()
        .filter_map(|l| {
            let (name, rest) = l.trim().split_once(" = beam(")?;
            let args: Vec<f32> = rest
                .split(',')
                .take(3)
                .map(|a| a.trim().parse().ok())
                .collect::<Option<_>>()?;
            Some((name.to_string(), (args[0], args[1], args[2])))
        })
        .collect()
}

#[test]
fn the_unit_types_are_the_test_game_units() {
    let lua = lua_units();
    let weapons = lua_weapons();
    assert_eq!(lua.len(), 7, "units in the Lua file: {:?}", lua.keys());
    assert_eq!(weapons.len(), 3);
    let table = UnitTable::test_game();
    assert_eq!(table.iter().count(), lua.len());
    // The engine numbers unit defs in the alphabetical order of their names, from 1.
    let names: Vec<&str> = table.iter().map(|t| t.def.name.as_str()).collect();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(names, sorted);
    for t in table.iter() {
        let mut ids = t.def.build_options.clone();
        ids.sort();
        assert_eq!(ids, t.def.build_options, "build options in id order");
    }
    for t in table.iter() {
        let d = &t.def;
        let u = lua
            .get(&d.name)
            .unwrap_or_else(|| panic!("{} not in the game", d.name));
        let num = |k: &str| u.number(k).unwrap_or(0.0);
        let name = &d.name;
        assert_eq!(
            u.fields.get("name"),
            Some(&d.human_name),
            "{name} human name"
        );
        assert_eq!(d.metal_cost, num("buildcostmetal"), "{name} metal");
        assert_eq!(d.energy_cost, num("buildcostenergy"), "{name} energy");
        assert_eq!(d.build_time, num("buildtime"), "{name} build time");
        assert_eq!(d.max_health, num("maxdamage"), "{name} health");
        assert_eq!(d.worker_time, num("workertime"), "{name} worker time");
        assert_eq!(d.metal_make, num("metalmake"), "{name} metal make");
        assert_eq!(d.energy_make, num("energymake"), "{name} energy make");
        assert_eq!(d.metal_storage, num("metalstorage"), "{name} metal storage");
        assert_eq!(
            d.energy_storage,
            num("energystorage"),
            "{name} energy storage"
        );
        assert_eq!(d.extracts_metal, num("extractsmetal"), "{name} extraction");
        assert_eq!(d.speed, num("maxvelocity") * 30.0, "{name} speed");
        assert_eq!(d.is_commander, u.flag("commander"), "{name} commander flag");
        assert_eq!(d.is_builder, u.flag("builder"), "{name} builder flag");
        assert_eq!(t.auto_heal, num("autoheal"), "{name} auto heal");
        if d.is_builder && d.speed > 0.0 {
            assert_eq!(
                t.build_distance,
                num("builddistance"),
                "{name} build distance"
            );
        }
        let (mobile, size) = match u.kind.as_str() {
            "mobile" => (true, 2),
            "building" => (false, u.size.expect("buildings have a size")),
            other => panic!("{name}: unknown kind {other}"),
        };
        assert_eq!(d.speed > 0.0, mobile, "{name} mobility");
        // The engine reports footprints in map squares: the unit file's footprint times 2.
        assert_eq!(d.footprint, (2 * size, 2 * size), "{name} footprint");
        let sight = u
            .number("sightdistance")
            .unwrap_or(if mobile { 400.0 } else { 250.0 });
        assert_eq!(t.los_radius, sight, "{name} sight");
        let mut options: Vec<String> = d
            .build_options
            .iter()
            .map(|o| table.get(*o).unwrap().def.name.clone())
            .collect();
        let mut lua_options: Vec<String> = u
            .fields
            .get("buildoptions")
            .map(|v| {
                v.trim_matches(|c| c == '{' || c == '}')
                    .split(',')
                    .map(|o| o.trim().trim_matches('"').to_string())
                    .filter(|o| !o.is_empty())
                    .collect()
            })
            .unwrap_or_default();
        options.sort();
        lua_options.sort();
        assert_eq!(options, lua_options, "{name} build options");
        let lua_weapon = u
            .fields
            .get("weapons")
            .map(|w| w.split('"').nth(1).expect("a weapon def name").to_string());
        match (d.weapons.as_slice(), lua_weapon) {
            ([], None) => {}
            ([w], Some(lw)) => {
                assert_eq!(w.name, lw, "{name} weapon");
                let (range, reload, damage) = weapons[&lw];
                assert_eq!((w.range, w.reload_time, w.damage), (range, reload, damage));
            }
            (ours, theirs) => panic!("{name}: weapons {ours:?} vs {theirs:?}"),
        }
    }
}
