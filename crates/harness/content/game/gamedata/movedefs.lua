-- One movement class: small kbots (all mobile units of the test game walk).
return {
  {
    name = "kbot2",
    footprintx = 2,
    footprintz = 2,
    maxslope = 36,
    maxwaterdepth = 22,
    crushstrength = 10,
    speedmodclass = 1, -- kbot
  },
}
