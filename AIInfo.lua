-- brAIIn's entry in the engine's list of Skirmish AIs. `braiin install` writes this file next to
-- libSkirmishAI.so with @VERSION@ replaced by the crate version (Cargo.toml is the one source of
-- the version). Keys are the engine's property names; `desc` is what lobbies may show as tooltip.
local info = {
	{ key = 'shortName',          value = 'BrAIIn',  desc = 'machine name of the AI' },
	{ key = 'version',            value = '@VERSION@', desc = 'version of the AI' },
	{ key = 'name',               value = 'brAIIn',  desc = 'human readable name' },
	{ key = 'description',        value = 'A reinforcement-learning AI: builders learn a build order (SMDP Q-learning with time-based reward shaping), attack groups learn where to strike.',
	                              desc = 'what this AI does' },
	{ key = 'loadSupported',      value = 'no',      desc = 'whether the AI can continue a saved game' },
	{ key = 'interfaceShortName', value = 'C',       desc = 'the AI interface it needs' },
	{ key = 'interfaceVersion',   value = '0.1',     desc = 'the lowest version of that interface it works with' },
}

return info
