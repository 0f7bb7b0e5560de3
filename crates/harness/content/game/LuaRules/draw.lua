-- Unsynced half of the match rules: once the synced half has ended the game, leave the engine so a
-- headless match process exits by itself.

local function quitIfOver()
  if Spring.GetGameRulesParam("braiin_game_over") == 1 then
    Spring.SendCommands("quitforce")
  end
end

function GameFrame(frame)
  quitIfOver()
end

function GameOver(winningAllyTeams)
  quitIfOver()
end

function Update()
  quitIfOver()
end
