-- The tier-1 units of the test game, with Balanced Annihilation-like costs and rates
-- (metal, energy, build time in builder work units; rates per game second).
-- Keys are lowercase: the engine's def post-processing reads them literally.

local function explodes(def)
  def.explodeas = "unit_explosion"
  def.selfdestructas = "unit_explosion"
  return def
end

local function mobile(def)
  explodes(def)
  def.movementclass = "kbot2"
  def.footprintx = 2
  def.footprintz = 2
  def.upright = true
  def.canmove = true
  def.canpatrol = true
  def.canguard = true
  def.acceleration = def.acceleration or 0.2
  def.brakerate = def.brakerate or 0.5
  def.turnrate = def.turnrate or 1100
  def.sightdistance = def.sightdistance or 400
  return def
end

local function building(def, size)
  explodes(def)
  def.yardmap = def.yardmap or string.rep("o", size * size)
  def.footprintx = size
  def.footprintz = size
  -- steeper than any slope of the generated map: every free land site is buildable
  def.maxslope = 30
  def.maxwaterdepth = 0
  def.sightdistance = def.sightdistance or 250
  def.category = def.category or "ALL NOTAIR NOTSUB NOTSHIP NOWEAPON SURFACE"
  return def
end

return {
  commander = mobile({
    name = "Commander",
    description = "Start unit: builds, fights, produces resources; losing it loses the game",
    objectname = "commander.s3o",
    buildcostmetal = 2667,
    buildcostenergy = 26667,
    buildtime = 75000,
    -- combat value for AIs' threat estimates. The default, metal + energy / 60 = 3111, prices a unit
    -- nobody builds; by sqrt(health x damage rate) it is worth about five light kbots (5 x 62.6)
    power = 320,
    maxdamage = 3000,
    autoheal = 2.5,
    builder = true,
    workertime = 300,
    builddistance = 120,
    canassist = true,
    canreclaim = true,
    canrepair = true,
    metalmake = 1.5,
    energymake = 25,
    metalstorage = 0,
    energystorage = 0,
    maxvelocity = 1.25,
    commander = true,
    sightdistance = 450,
    category = "ALL COMMANDER MOBILE WEAPON NOTAIR NOTSUB NOTSHIP SURFACE",
    buildoptions = { "kbotlab", "mex", "solar", "llt" },
    weapons = { { name = "commander_laser" } },
    customparams = { iscommander = "1", role = "commander" },
  }),

  conkbot = mobile({
    name = "Construction Kbot",
    description = "Tech 1 builder",
    objectname = "conkbot.s3o",
    buildcostmetal = 109,
    buildcostenergy = 1622,
    buildtime = 3453,
    maxdamage = 290,
    builder = true,
    workertime = 80,
    builddistance = 90,
    canassist = true,
    canreclaim = true,
    canrepair = true,
    maxvelocity = 1.2,
    category = "ALL MOBILE NOTAIR NOTSUB NOTSHIP NOWEAPON SURFACE",
    buildoptions = { "kbotlab", "mex", "solar", "llt" },
    customparams = { role = "builder" },
  }),

  lightkbot = mobile({
    name = "Light Kbot",
    description = "Fast light attack kbot",
    objectname = "lightkbot.s3o",
    buildcostmetal = 47,
    buildcostenergy = 938,
    buildtime = 1420,
    maxdamage = 300,
    maxvelocity = 2.8,
    canattack = true,
    canfight = true,
    category = "ALL MOBILE WEAPON NOTAIR NOTSUB NOTSHIP SURFACE",
    weapons = { { name = "kbot_laser" } },
    customparams = { role = "attack" },
  }),

  kbotlab = building({
    name = "Kbot Lab",
    description = "Produces kbots",
    objectname = "kbotlab.s3o",
    buildcostmetal = 650,
    buildcostenergy = 1200,
    buildtime = 6500,
    maxdamage = 2900,
    builder = true,
    workertime = 100,
    builddistance = 100,
    canmove = true, -- lets produced units take move orders from the lab
    canpatrol = true,
    canguard = true,
    -- an open corridor through the middle when the yard is open
    yardmap = "occcco occcco occcco occcco occcco occcco",
    buildoptions = { "conkbot", "lightkbot" },
    customparams = { role = "factory" },
  }, 6),

  mex = building({
    name = "Metal Extractor",
    description = "Extracts metal from the spot below it",
    objectname = "mex.s3o",
    buildcostmetal = 53,
    buildcostenergy = 560,
    buildtime = 1800,
    maxdamage = 280,
    extractsmetal = 0.001,
    metalstorage = 50,
    activatewhenbuilt = true,
    onoffable = true,
    customparams = { role = "metal" },
  }, 3),

  solar = building({
    name = "Solar Collector",
    description = "Produces energy",
    objectname = "solar.s3o",
    buildcostmetal = 150,
    buildcostenergy = 0,
    buildtime = 2800,
    maxdamage = 500,
    energymake = 20,
    energystorage = 50,
    customparams = { role = "energy" },
  }, 4),

  llt = building({
    name = "Light Laser Tower",
    description = "Light defence tower",
    objectname = "llt.s3o",
    buildcostmetal = 86,
    buildcostenergy = 679,
    buildtime = 2662,
    maxdamage = 560,
    sightdistance = 470,
    canattack = true,
    category = "ALL WEAPON NOTAIR NOTSUB NOTSHIP SURFACE",
    weapons = { { name = "tower_laser" } },
    customparams = { role = "defence" },
  }, 2),
}
