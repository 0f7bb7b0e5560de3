use super::*;

// A tiny engine: we are team 0; unit 1 is ours at (0,0,0), unit 2 an enemy in sight, unit 3
// an enemy whose position the engine does not reveal (it answers (0,0,0)).
unsafe extern "C" fn my_team(_ai: c_int) -> c_int {
    0
}
unsafe extern "C" fn unit_defs(_ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
    if !ids.is_null() && max >= 1 {
        // SAFETY: the caller gave room for `max` ids.
        unsafe { *ids = 1 };
    }
    1
}
unsafe extern "C" fn enemies(_ai: c_int, ids: *mut c_int, max: c_int) -> c_int {
    if ids.is_null() || max < 2 {
        return 0;
    }
    // SAFETY: the caller gave room for `max` >= 2 ids.
    unsafe {
        *ids = 2;
        *ids.add(1) = 3;
    }
    2
}
unsafe extern "C" fn unit_def(_ai: c_int, _unit: c_int) -> c_int {
    1
}
unsafe extern "C" fn unit_team(_ai: c_int, unit: c_int) -> c_int {
    if unit == 1 {
        0
    } else {
        1
    }
}
unsafe extern "C" fn unit_pos(_ai: c_int, unit: c_int, out: *mut f32) {
    let pos = if unit == 2 {
        [100.0, 5.0, 200.0]
    } else {
        [0.0; 3]
    };
    // SAFETY: the caller passes room for three floats.
    unsafe { std::ptr::copy_nonoverlapping(pos.as_ptr(), out, 3) };
}

fn table(with_pos: bool) -> SSkirmishAICallback {
    // SAFETY: the table is plain data, all of it optional function pointers (None when zero).
    let mut t: SSkirmishAICallback = unsafe { std::mem::zeroed() };
    t.Game_getMyTeam = Some(my_team);
    t.getUnitDefs = Some(unit_defs);
    t.getEnemyUnitsInRadarAndLos = Some(enemies);
    t.Unit_getDef = Some(unit_def);
    t.Unit_getTeam = Some(unit_team);
    if with_pos {
        t.Unit_getPos = Some(unit_pos);
    }
    t
}

#[test]
fn enemies_without_a_revealed_position_are_unknown() {
    let t = table(true);
    let game = EngineGame::new(Callback::new(7, &t).unwrap()).unwrap();
    let seen: Vec<(UnitId, Pos)> = game.enemy_units().iter().map(|u| (u.id, u.pos)).collect();
    assert_eq!(seen, vec![(2, Pos::new(100.0, 5.0, 200.0))]);
    assert!(game.unit(3).is_none());
    // Our own units keep whatever position the engine gives.
    assert_eq!(game.unit(1).map(|u| u.pos), Some(Pos::default()));
    // Without the position call no enemy is known at all.
    let t = table(false);
    let game = EngineGame::new(Callback::new(7, &t).unwrap()).unwrap();
    assert!(game.enemy_units().is_empty());
    assert!(game.unit(1).is_some());
}
