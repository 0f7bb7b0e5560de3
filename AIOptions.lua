-- brAIIn's lobby options. The engine hands their values to the AI as text; the AI reads them
-- through Game::option(key). Unknown or unreadable values are logged and the default is kept.

-- One option; its description ends with its key, the name start scripts give it by.
local function option(key, name, type, def, desc, more)
	local o = more or {}
	o.key, o.name, o.type, o.def = key, name, type, def
	o.desc = desc .. '\nkey: ' .. key
	return o
end

-- An option with a list of values, each given as { key, name, description }.
local function list(key, name, def, desc, values)
	local items = {}
	for i, v in ipairs(values) do
		items[i] = { key = v[1], name = v[2], desc = v[3] }
	end
	return option(key, name, 'list', def, desc, { items = items })
end

local options = {
	option('learning', 'Learning', 'bool', true,
		'Whether the builders and the army keep learning during the game (and save what they learnt).'),
	option('epsilon', 'Exploration', 'number', 0.1,
		'Share of decisions taken at random to explore while learning (epsilon of the epsilon-greedy policy); with learning off nothing explores.',
		{ min = 0.0, max = 1.0, step = 0.01 }),
	list('builder_policy', 'Builders Follow', 'learned',
		'Who decides what the builders build when they do not explore: the learned table (where it values a well-tried action clearly above the rule) or the built-in rule. With the rule the table still learns from the game.',
		{
			{ 'learned', 'Learned Table', 'The rule, overruled where the table values an action tried at least 30 times clearly higher.' },
			{ 'rule',    'Rule',          'The built-in rule everywhere.' },
		}),
	list('attack_selector', 'Attack Targets', 'learned',
		'Who chooses the targets of the attack groups: the learned parametrised state selector, or the rule (the most valuable known enemy per distance).',
		{
			{ 'learned', 'Learned Selector', 'The learned attack table over the threat map.' },
			{ 'nearest', 'Nearest Valuable', 'The most valuable known enemy per distance.' },
		}),
	option('pretrained', 'Start From Table', 'string', '',
		'A learned builders table to start from when this game has none yet (a file written by braiin train-world), or empty for the table shipped with the AI for this game, if there is one.'),
	option('pretrained_attack', 'Start From Attack Table', 'string', '',
		'A learned attack table to start from when this game has none yet (a file written by braiin experiment ch5 --save or braiin train-world), or empty for the table shipped with the AI for this game, if there is one.'),
	option('dump_game', 'Write Game File', 'string', '',
		'A path where the AI writes, at the first game frame, the game as it reads it (unit types, map, start resources) as a JSON game file (braiin dump-game sets it), or empty for none.'),
	list('script', 'Play A Script', 'none',
		"Play a fixed script instead of the learning AI: the simulator's scripted base (braiin fidelity plays it in the engine and in the simulator to compare them), or the one that also attacks in waves; none for the AI itself.",
		{
			{ 'none',     'None',     'The AI itself.' },
			{ 'scripted', 'Scripted', 'Extractors, energy, a factory, towers; the army defends the base.' },
			{ 'attacker', 'Attacker', 'The same base; every eight combat units attack the enemy start.' },
			{ 'combat',   'Combat',   'Place the units of combat_units facing the other team across the map centre (a cheat, allowed with one player) and fight (braiin fidelity --combat).' },
		}),
	option('combat_units', 'Combat Units', 'string', '',
		'The units the combat script places, as DEF:COUNT[,DEF:COUNT...] with unit def names, e.g. armpw:12,armrock:4.'),
	option('trace', 'Write Trace', 'string', '',
		'A path where the AI writes its economy once a second every unit it finished and lost, as JSON (braiin fidelity sets it), or empty for none.'),
	list('log_level', 'Log Level', 'info',
		'How much the AI writes into the engine log (infolog.txt).',
		{
			{ 'error', 'Errors',   'Only errors.' },
			{ 'warn',  'Warnings', 'Errors and warnings.' },
			{ 'info',  'Info',     'Start, economy reports and what was built.' },
			{ 'debug', 'Debug',    'Also every decision and order.' },
			{ 'trace', 'Trace',    'Everything, including ignored events.' },
		}),
}

return options
