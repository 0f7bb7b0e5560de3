-- Weapons of the test game: instant-hit beam lasers, so combat depends on range, reload and damage only.
local function beam(range, reload, damage, description)
  return {
    name = description,
    weapontype = "BeamLaser",
    range = range,
    reloadtime = reload,
    beamtime = 0.1,
    areaofeffect = 8,
    weaponvelocity = 1000,
    tolerance = 10000,
    firetolerance = 10000,
    turret = true,
    avoidfeature = false,
    impulseboost = 0,
    impulsefactor = 0,
    targetmoveerror = 0,
    damage = { default = damage },
  }
end

return {
  commander_laser = beam(300, 0.9, 70, "Commander laser"),
  kbot_laser = beam(180, 0.6, 18, "Light kbot laser"),
  tower_laser = beam(430, 1.2, 75, "Light laser tower beam"),
  unit_explosion = {
    name = "Unit explosion",
    weapontype = "Cannon",
    areaofeffect = 48,
    edgeeffectiveness = 0.5,
    impulseboost = 0,
    impulsefactor = 0,
    damage = { default = 20 },
  },
}
