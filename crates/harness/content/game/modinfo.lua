-- The brAIIn test game: a Balanced Annihilation-like tier-1 economy in seven units.
return {
  name = "BraiinBA",
  shortname = "BBA",
  game = "BraiinBA",
  shortgame = "BBA",
  version = "1",
  mutator = "",
  description = "brAIIn test game: commander, construction kbot, kbot lab, metal extractor, solar collector, light kbot, light laser tower",
  url = "",
  modtype = 1,
  -- headless Spring aborts without the default cursors
  depend = { "Spring Cursors" },
}
