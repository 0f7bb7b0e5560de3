-- brAIIn's match statistics for games that are not our own (Balanced Annihilation and the like).
-- `braiin match` writes this widget into the run's write dir, with the tags and names filled in from
-- the Rust side (sim/src/engine/game.rs), and enables it in the game's widget config.
--  * every @PROGRESS_SECONDS@ game seconds: one line "@PROGRESS_TAG@ {json}" with each team's
--    running totals (the engine's team statistics, Spring.GetTeamResourceStats);
--  * at the first game frame: one line "@MAP_TAG@ {json}" with what the engine made of the map
--    (geothermal features, ground height range, wind and tidal strength);
--  * at the game's end (GameOver) or at the time limit (modoption maxgameseconds): one line
--    "@RESULT_TAG@ {json}" in the format of the test game's result line, then the engine quits.
-- The host is a spectator with full view, so it sees every team's units and statistics.

function widget:GetInfo()
  return {
    name = "@WIDGET_NAME@",
    desc = "Writes per-team match statistics to the infolog for brAIIn's match runner",
    author = "brAIIn",
    date = "2026",
    license = "GPL-2.0-or-later",
    layer = 0,
    enabled = true,
  }
end

local RESULT_TAG = "@RESULT_TAG@"
local PROGRESS_TAG = "@PROGRESS_TAG@"
local MAP_TAG = "@MAP_TAG@"
local PROGRESS_SECONDS = @PROGRESS_SECONDS@
local FRAMES_PER_SECOND = 30
-- units finished this early are the start units the game spawns, not built ones
local START_UNIT_FRAMES = 10

local modOptions = Spring.GetModOptions() or {}
local limitSeconds = tonumber(modOptions.maxgameseconds) or 0
local GAIA = Spring.GetGaiaTeamID()

local built = {}   -- teamID -> unit def name -> count
local done = false

local function playingTeams()
  local out = {}
  for _, teamID in ipairs(Spring.GetTeamList()) do
    if teamID ~= GAIA then out[#out + 1] = teamID end
  end
  return out
end

local function allyTeamOf(teamID)
  return select(6, Spring.GetTeamInfo(teamID)) or -1
end

local function isCommander(unitDefID)
  local ud = UnitDefs[unitDefID]
  return ud ~= nil and ud.customParams ~= nil and ud.customParams.iscommander ~= nil
end

-- JSON for the infolog lines (json.lua).
local toJson = jsonWriter("%.3f")

-- The engine's team statistics: Spring.GetTeamStatsHistory in Spring 106 (older engines named it
-- GetTeamStatistics). Called with a team it gives the number of entries; with a (1-based) range,
-- the entries, as one list (106) or one table each.
local getStats = Spring.GetTeamStatsHistory or Spring.GetTeamStatistics

-- The team's newest statistics entry (the engine adds one per period; the last is the running one).
local function latestStatistics(teamID)
  if getStats == nil then return {} end
  local count = getStats(teamID)
  if type(count) ~= "number" or count < 1 then return {} end
  local best = nil
  local function consider(e)
    if type(e) == "table" and e.frame ~= nil and (best == nil or e.frame >= best.frame) then best = e end
  end
  for _, r in ipairs({ getStats(teamID, count, count) }) do
    if type(r) == "table" then
      if r.frame ~= nil then consider(r) else for _, e in ipairs(r) do consider(e) end end
    end
  end
  return best or {}
end

-- Finished units alive by def name, their count and whether a commander is among them.
local function aliveUnits(teamID)
  local alive, total, commander = {}, 0, false
  for _, unitID in ipairs(Spring.GetTeamUnits(teamID) or {}) do
    -- at GameOver the unit whose death ended the game may still be listed, dying
    local health, _, _, _, progress = Spring.GetUnitHealth(unitID)
    local dying = Spring.GetUnitIsDead(unitID) or (health ~= nil and health <= 0)
    if not dying and (progress == nil or progress >= 1) then
      local unitDefID = Spring.GetUnitDefID(unitID)
      local ud = unitDefID and UnitDefs[unitDefID]
      if ud then
        alive[ud.name] = (alive[ud.name] or 0) + 1
        total = total + 1
        if isCommander(unitDefID) then commander = true end
      end
    end
  end
  return alive, total, commander
end

local function metalAndEnergyProduced(teamID, stats)
  local _, metal = Spring.GetTeamResourceStats(teamID, "metal")
  local _, energy = Spring.GetTeamResourceStats(teamID, "energy")
  return metal or stats.metalProduced or 0, energy or stats.energyProduced or 0
end

local function teamRecord(teamID)
  local stats = latestStatistics(teamID)
  local alive, total, commander = aliveUnits(teamID)
  local metalProduced, energyProduced = metalAndEnergyProduced(teamID, stats)
  local metal, metalStorage = Spring.GetTeamResources(teamID, "metal")
  local energy, energyStorage = Spring.GetTeamResources(teamID, "energy")
  local x, _, z = Spring.GetTeamStartPosition(teamID)
  return {
    team = teamID,
    ally_team = allyTeamOf(teamID),
    built = built[teamID] or {},
    alive = alive,
    alive_total = total,
    commander_alive = commander,
    lost = stats.unitsDied or 0,
    kills = stats.unitsKilled or 0,
    units_produced = stats.unitsProduced or 0,
    damage_dealt = stats.damageDealt or 0,
    damage_taken = stats.damageReceived or 0,
    metal_produced = metalProduced,
    energy_produced = energyProduced,
    stats_metal_produced = stats.metalProduced or 0,
    stats_frame = stats.frame or 0,
    metal = metal or 0,
    energy = energy or 0,
    metal_storage = metalStorage or 0,
    energy_storage = energyStorage or 0,
    start_x = x or -1,
    start_z = z or -1,
  }
end

-- Metal each team's mobile builders made beyond what their type makes by itself: what they
-- reclaimed (wrecks, rocks). The engine keeps no such statistic; the builders' metal-making rate
-- is sampled once a game second and summed.
local reclaimed = {}   -- teamID -> metal
local function sampleReclaim()
  for _, teamID in ipairs(playingTeams()) do
    local sum = reclaimed[teamID] or 0
    for _, unitID in ipairs(Spring.GetTeamUnits(teamID) or {}) do
      local ud = UnitDefs[Spring.GetUnitDefID(unitID) or -1]
      if ud ~= nil and ud.isBuilder and ud.canMove then
        local make = Spring.GetUnitResources(unitID) or 0
        sum = sum + math.max(0, make - (ud.metalMake or 0))
      end
    end
    reclaimed[teamID] = sum
  end
end

local function writeProgress(frame)
  local teams = {}
  for _, teamID in ipairs(playingTeams()) do
    local stats = latestStatistics(teamID)
    local _, total, commander = aliveUnits(teamID)
    local metalProduced, energyProduced = metalAndEnergyProduced(teamID, stats)
    teams[#teams + 1] = {
      team = teamID,
      metal_produced = metalProduced,
      metal_reclaimed = reclaimed[teamID] or 0,
      energy_produced = energyProduced,
      units_produced = stats.unitsProduced or 0,
      units_killed = stats.unitsKilled or 0,
      units_died = stats.unitsDied or 0,
      alive_total = total,
      commander_alive = commander,
    }
  end
  Spring.Echo(PROGRESS_TAG .. " " .. toJson({
    frame = frame,
    game_seconds = frame / FRAMES_PER_SECOND,
    teams = teams,
  }))
end

-- The ally team left standing: the one whose teams still have a commander, else the one with a
-- team that is not dead; nil when none or several are.
local function standingAllyTeam()
  local withCommander, notDead = {}, {}
  local nCommander, nNotDead = 0, 0
  for _, teamID in ipairs(playingTeams()) do
    local ally = allyTeamOf(teamID)
    local _, _, commander = aliveUnits(teamID)
    if commander and not withCommander[ally] then
      withCommander[ally] = true
      nCommander = nCommander + 1
    end
    local isDead = select(3, Spring.GetTeamInfo(teamID))
    if not isDead and not notDead[ally] then
      notDead[ally] = true
      nNotDead = nNotDead + 1
    end
  end
  local pick = function(set) for ally in pairs(set) do return ally end end
  if nCommander == 1 then return pick(withCommander) end
  if nCommander == 0 and nNotDead == 1 then return pick(notDead) end
  return nil
end

local function writeResult(reason)
  local frame = Spring.GetGameFrame()
  local winner = -1
  if reason == "game_over" then
    local ally = standingAllyTeam()
    if ally ~= nil then
      reason, winner = "victory", ally
    else
      reason = "draw"
    end
  end
  writeProgress(frame)
  local teams = {}
  for _, teamID in ipairs(playingTeams()) do teams[#teams + 1] = teamRecord(teamID) end
  Spring.Echo(RESULT_TAG .. " " .. toJson({
    reason = reason,
    frame = frame,
    game_seconds = frame / FRAMES_PER_SECOND,
    winner_ally_team = winner,
    teams = teams,
  }))
end

-- Writes the result and ends the run; an error is logged (the runner then reports a missing
-- result) rather than leaving the game running without its statistics.
local function finish(reason)
  if done then return end
  done = true
  local ok, err = pcall(writeResult, reason)
  if not ok then
    Spring.Echo("@WIDGET_NAME@: error: " .. tostring(err))
  end
  Spring.SendCommands("quitforce")
end

local function writeMap()
  local vents = 0
  for _, featureID in ipairs(Spring.GetAllFeatures() or {}) do
    local fd = FeatureDefs[Spring.GetFeatureDefID(featureID)]
    if fd ~= nil and fd.geoThermal then vents = vents + 1 end
  end
  local minHeight, maxHeight = Spring.GetGroundExtremes()
  Spring.Echo(MAP_TAG .. " " .. toJson({
    name = Game.mapName,
    size_x = Game.mapSizeX,
    size_z = Game.mapSizeZ,
    geovents = vents,
    min_height = minHeight or 0,
    max_height = maxHeight or 0,
    wind_min = Game.windMin or -1,
    wind_max = Game.windMax or -1,
    tidal = Game.tidal or -1,
  }))
end

function widget:Initialize()
  Spring.Echo("@WIDGET_NAME@: time limit " .. limitSeconds .. " game seconds")
end

function widget:UnitFinished(unitID, unitDefID, teamID)
  if Spring.GetGameFrame() < START_UNIT_FRAMES or teamID == GAIA then return end
  local ud = UnitDefs[unitDefID]
  if ud == nil then return end
  local counts = built[teamID] or {}
  counts[ud.name] = (counts[ud.name] or 0) + 1
  built[teamID] = counts
end

function widget:GameFrame(frame)
  if done then return end
  if frame == 1 then
    local ok, err = pcall(writeMap)
    if not ok then Spring.Echo("@WIDGET_NAME@: error: " .. tostring(err)) end
  end
  if limitSeconds > 0 and frame >= limitSeconds * FRAMES_PER_SECOND then
    finish("time_limit")
    return
  end
  if frame % FRAMES_PER_SECOND == 0 then
    local ok, err = pcall(sampleReclaim)
    if not ok then Spring.Echo("brAIIn match stats: error: " .. tostring(err)) end
  end
  if frame > 0 and frame % (PROGRESS_SECONDS * FRAMES_PER_SECOND) == 0 then
    local ok, err = pcall(writeProgress, frame)
    if not ok then
      Spring.Echo("@WIDGET_NAME@: error: " .. tostring(err))
      finish("error")
    end
  end
end

function widget:GameOver()
  finish("game_over")
end
