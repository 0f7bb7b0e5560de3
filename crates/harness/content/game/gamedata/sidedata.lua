-- A single side; LuaRules spawns its start unit (the engine does not).
return {
  { name = "Arm", startunit = "commander" },
}
