-- brAIIn's lobby options. The engine hands their values to the AI as text; the AI reads them
-- through Game::option(key). Unknown or unreadable values are logged and the default is kept.
local options = {
	{
		key  = 'learning',
		name = 'Learning',
		desc = 'Whether the builders and the army keep learning during the game (and save what they learnt).\nkey: learning',
		type = 'bool',
		def  = true,
	},
	{
		key  = 'epsilon',
		name = 'Exploration',
		desc = 'Share of decisions taken at random to explore (epsilon of the epsilon-greedy policy).\nkey: epsilon',
		type = 'number',
		def  = 0.1,
		min  = 0.0,
		max  = 1.0,
		step = 0.01,
	},
	{
		key  = 'builder_policy',
		name = 'Builders Follow',
		desc = 'Who decides what the builders build when they do not explore: the learned table (where its states are experienced) or the built-in rule. With the rule the table still learns from the game.\nkey: builder_policy',
		type = 'list',
		def  = 'rule',
		items = {
			{ key = 'learned', name = 'Learned Table', desc = 'The learned values, where every offered action was tried five times; the rule elsewhere.' },
			{ key = 'rule',    name = 'Rule',          desc = 'The built-in rule everywhere.' },
		},
	},
	{
		key  = 'attack_selector',
		name = 'Attack Targets',
		desc = 'Who chooses the targets of the attack groups: the learned parametrised state selector, or the rule (the most valuable known enemy per distance).\nkey: attack_selector',
		type = 'list',
		def  = 'learned',
		items = {
			{ key = 'learned', name = 'Learned Selector', desc = 'The learned attack table over the threat map.' },
			{ key = 'nearest', name = 'Nearest Valuable', desc = 'The most valuable known enemy per distance.' },
		},
	},
	{
		key  = 'pretrained',
		name = 'Start From Table',
		desc = 'A learned builders table to start from when this game has none yet (a file written by braiin train-world), or empty for the table shipped with the AI for this game, if there is one.\nkey: pretrained',
		type = 'string',
		def  = '',
	},
	{
		key  = 'pretrained_attack',
		name = 'Start From Attack Table',
		desc = 'A learned attack table to start from when this game has none yet (a file written by braiin experiment ch5 --save or braiin train-world), or empty for the table shipped with the AI for this game, if there is one.\nkey: pretrained_attack',
		type = 'string',
		def  = '',
	},
	{
		key  = 'dump_game',
		name = 'Write Game File',
		desc = 'A path where the AI writes, at the first game frame, the game as it reads it (unit types, map, start resources) as a JSON game file (braiin dump-game sets it), or empty for none.\nkey: dump_game',
		type = 'string',
		def  = '',
	},
	{
		key  = 'script',
		name = 'Play A Script',
		desc = 'Play a fixed script instead of the learning AI: the simulator\'s scripted base (braiin fidelity plays it in the engine and in the simulator to compare them), or the one that also attacks in waves; empty for the AI itself.\nkey: script',
		type = 'list',
		def  = 'none',
		items = {
			{ key = 'none',     name = 'None',     desc = 'The AI itself.' },
			{ key = 'scripted', name = 'Scripted', desc = 'Extractors, energy, a factory, towers; the army defends the base.' },
			{ key = 'attacker', name = 'Attacker', desc = 'The same base; every eight combat units attack the enemy start.' },
		},
	},
	{
		key  = 'trace',
		name = 'Write Trace',
		desc = 'A path where the AI writes its economy once a second and every unit it finished, as JSON (braiin fidelity sets it), or empty for none.\nkey: trace',
		type = 'string',
		def  = '',
	},
	{
		key  = 'log_level',
		name = 'Log Level',
		desc = 'How much the AI writes into the engine log (infolog.txt).\nkey: log_level',
		type = 'list',
		def  = 'info',
		items = {
			{ key = 'error', name = 'Errors',   desc = 'Only errors.' },
			{ key = 'warn',  name = 'Warnings', desc = 'Errors and warnings.' },
			{ key = 'info',  name = 'Info',     desc = 'Start, economy reports and what was built.' },
			{ key = 'debug', name = 'Debug',    desc = 'Also every decision and order.' },
			{ key = 'trace', name = 'Trace',    desc = 'Everything, including ignored events.' },
		},
	},
}

return options
