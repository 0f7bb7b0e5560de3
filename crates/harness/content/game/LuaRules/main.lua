-- Synced match rules of the brAIIn test game.
--  * gives every unit a small Lua unit script (without one, builders never build, factories never
--    produce and weapons never fire);
--  * spawns each team's commander at its start position;
--  * ends the game when only one ally team still has its commander (and any unit), or at the
--    game-time limit of the modoption "maxgameseconds";
--  * counts per-team statistics and writes them, at the end, as one JSON line to the infolog:
--    "BRAIIN_MATCH_RESULT {...}".

local GAIA = Spring.GetGaiaTeamID()
local FRAMES_PER_SECOND = 30
local RESULT_TAG = "BRAIIN_MATCH_RESULT"

local modOptions = Spring.GetModOptions() or {}
local maxGameSeconds = tonumber(modOptions.maxgameseconds) or 0

local teams = {}        -- teamID -> statistics
local commanders = {}   -- unitID -> teamID
local spawned = {}      -- unitID -> true for start units (not counted as built)
local finished = {}     -- unitID -> true once construction is complete
local gameOver = false
local spawning = false  -- CreateUnit calls UnitCreated/UnitFinished before it returns

local function teamStats(teamID)
  local t = teams[teamID]
  if t == nil then
    t = {
      team = teamID,
      ally_team = select(6, Spring.GetTeamInfo(teamID)),
      built = {},
      lost = 0,
      kills = 0,
      damage_dealt = 0,
      damage_taken = 0,
      commander_alive = false,
      commander_spawned = false,
      start_x = -1,
      start_z = -1,
    }
    teams[teamID] = t
  end
  return t
end

-- JSON for the result line (json.lua).
local toJson = jsonWriter("%.4f")

--------------------------------------------------------------------------------
-- Unit scripts

local function createUnitScript(unitID, unitDefID)
  local unitDef = UnitDefs[unitDefID]
  local isFactory = unitDef.isFactory
  local SetUnitValue = Spring.UnitScript.SetUnitValue
  local function piece() return 1 end
  local function setBuildStance(on)
    SetUnitValue(COB.INBUILDSTANCE, on and 1 or 0)
  end
  local callins = {
    QueryWeapon = piece,
    AimFromWeapon = piece,
    QueryNanoPiece = piece,
    QueryBuildInfo = piece,
    AimWeapon = function(weaponNum, heading, pitch)
      Spring.SetUnitWeaponState(unitID, weaponNum, "aimReady", 1)
      return true
    end,
    StartBuilding = function() setBuildStance(true) end,
    StopBuilding = function()
      if not isFactory then setBuildStance(false) end
    end,
    Activate = function()
      if isFactory then
        SetUnitValue(COB.YARD_OPEN, 1)
        setBuildStance(true)
      end
    end,
    Deactivate = function()
      if isFactory then
        setBuildStance(false)
        SetUnitValue(COB.YARD_OPEN, 0)
      end
    end,
  }
  Spring.UnitScript.CreateScript(unitID, callins)
end

--------------------------------------------------------------------------------
-- Match flow

local function commanderDefName()
  for _, ud in pairs(UnitDefs) do
    if ud.customParams and ud.customParams.iscommander == "1" then
      return ud.name
    end
  end
  return "commander"
end

local function spawnCommanders()
  local name = commanderDefName()
  local centreX, centreZ = Game.mapSizeX / 2, Game.mapSizeZ / 2
  for _, teamID in ipairs(Spring.GetTeamList()) do
    if teamID ~= GAIA then
      local t = teamStats(teamID)
      local x, y, z = Spring.GetTeamStartPosition(teamID)
      if x == nil or x < 0 then
        x, z = centreX, centreZ
      end
      y = Spring.GetGroundHeight(x, z)
      local facing
      if math.abs(centreX - x) > math.abs(centreZ - z) then
        facing = (centreX > x) and "e" or "w"
      else
        facing = (centreZ > z) and "s" or "n"
      end
      t.start_x, t.start_z = x, z
      spawning = true
      local unitID = Spring.CreateUnit(name, x, y, z, facing, teamID)
      spawning = false
      if unitID then
        commanders[unitID] = teamID
        spawned[unitID] = true
        finished[unitID] = true
        t.commander_alive = true
        t.commander_spawned = true
      else
        Spring.Log("braiin", LOG.ERROR, "could not spawn the commander of team " .. teamID)
      end
    end
  end
end

local function aliveByKind(teamID)
  local alive, total = {}, 0
  for _, unitID in ipairs(Spring.GetTeamUnits(teamID) or {}) do
    if finished[unitID] then
      local ud = UnitDefs[Spring.GetUnitDefID(unitID)]
      alive[ud.name] = (alive[ud.name] or 0) + 1
      total = total + 1
    end
  end
  return alive, total
end

local function endGame(winnerAllyTeam, reason)
  if gameOver then return end
  gameOver = true
  local result = {
    reason = reason,
    frame = Spring.GetGameFrame(),
    game_seconds = Spring.GetGameFrame() / FRAMES_PER_SECOND,
    winner_ally_team = winnerAllyTeam or -1,
    teams = {},
  }
  for _, teamID in ipairs(Spring.GetTeamList()) do
    if teamID ~= GAIA then
      local t = teamStats(teamID)
      local alive, total = aliveByKind(teamID)
      local _, metalProduced = Spring.GetTeamResourceStats(teamID, "metal")
      local _, energyProduced = Spring.GetTeamResourceStats(teamID, "energy")
      local metal, metalStorage = Spring.GetTeamResources(teamID, "metal")
      local energy, energyStorage = Spring.GetTeamResources(teamID, "energy")
      t.alive = alive
      t.alive_total = total
      t.metal_produced = metalProduced or 0
      t.energy_produced = energyProduced or 0
      t.metal = metal or 0
      t.energy = energy or 0
      t.metal_storage = metalStorage or 0
      t.energy_storage = energyStorage or 0
      result.teams[#result.teams + 1] = t
    end
  end
  Spring.Echo(RESULT_TAG .. " " .. toJson(result))
  Spring.SetGameRulesParam("braiin_game_over", 1)
  if winnerAllyTeam then
    Spring.GameOver({ winnerAllyTeam })
  else
    Spring.GameOver({})
  end
end

local function teamIsOut(teamID)
  local t = teamStats(teamID)
  if t.commander_spawned and not t.commander_alive then return true end
  local units = Spring.GetTeamUnits(teamID)
  return units == nil or #units == 0
end

local function checkVictory()
  local standing, count = nil, 0
  for _, allyTeamID in ipairs(Spring.GetAllyTeamList()) do
    local alive = false
    for _, teamID in ipairs(Spring.GetTeamList(allyTeamID) or {}) do
      if teamID ~= GAIA and not teamIsOut(teamID) then alive = true end
    end
    if alive then
      standing, count = allyTeamID, count + 1
    end
  end
  if count == 1 then
    endGame(standing, "victory")
  elseif count == 0 then
    endGame(nil, "draw")
  end
end

--------------------------------------------------------------------------------
-- Call-ins

function Initialize()
  for _, teamID in ipairs(Spring.GetTeamList()) do
    if teamID ~= GAIA then
      teamStats(teamID)
    end
  end
  Spring.Echo("BRAIIN_MATCH_RULES maxgameseconds=" .. maxGameSeconds)
end

function GameStart()
  -- the engine gives no start resources, and resets what Initialize() would set: BA's usual
  -- 1000 of each, with room for exactly that
  for _, teamID in ipairs(Spring.GetTeamList()) do
    if teamID ~= GAIA then
      Spring.SetTeamResource(teamID, "ms", 1000)
      Spring.SetTeamResource(teamID, "es", 1000)
      Spring.SetTeamResource(teamID, "m", 1000)
      Spring.SetTeamResource(teamID, "e", 1000)
    end
  end
  spawnCommanders()
end

function UnitCreated(unitID, unitDefID, teamID, builderID)
  createUnitScript(unitID, unitDefID)
end

function UnitFinished(unitID, unitDefID, teamID)
  finished[unitID] = true
  if spawning or spawned[unitID] then return end
  local t = teamStats(teamID)
  local name = UnitDefs[unitDefID].name
  t.built[name] = (t.built[name] or 0) + 1
end

function UnitDamaged(unitID, unitDefID, unitTeam, damage, paralyzer, weaponDefID, projectileID,
                     attackerID, attackerDefID, attackerTeam)
  if paralyzer or damage <= 0 then return end
  teamStats(unitTeam).damage_taken = teamStats(unitTeam).damage_taken + damage
  if attackerTeam ~= nil and attackerTeam ~= GAIA and not Spring.AreTeamsAllied(attackerTeam, unitTeam) then
    local t = teamStats(attackerTeam)
    t.damage_dealt = t.damage_dealt + damage
  end
end

function UnitDestroyed(unitID, unitDefID, teamID, attackerID, attackerDefID, attackerTeam)
  if finished[unitID] and teamID ~= GAIA then
    teamStats(teamID).lost = teamStats(teamID).lost + 1
    if attackerTeam ~= nil and attackerTeam ~= GAIA and not Spring.AreTeamsAllied(attackerTeam, teamID) then
      teamStats(attackerTeam).kills = teamStats(attackerTeam).kills + 1
    end
  end
  if commanders[unitID] then
    teamStats(commanders[unitID]).commander_alive = false
    commanders[unitID] = nil
  end
  finished[unitID] = nil
  spawned[unitID] = nil
end

function UnitGiven(unitID, unitDefID, newTeam, oldTeam)
  if commanders[unitID] then
    teamStats(oldTeam).commander_alive = false
    commanders[unitID] = nil
  end
end

function GameFrame(frame)
  if gameOver then return end
  if maxGameSeconds > 0 and frame >= maxGameSeconds * FRAMES_PER_SECOND then
    endGame(nil, "time_limit")
    return
  end
  if frame > FRAMES_PER_SECOND and frame % 15 == 0 then
    checkVictory()
  end
end
