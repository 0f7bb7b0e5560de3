-- The JSON writer of our infolog lines, shared by the test game's LuaRules and the match statistics
-- widget (the harness puts this file before each of them). jsonWriter(fractionFormat) returns
-- toJson: tables with a first element are arrays, other tables objects with sorted keys; numbers
-- without a fraction are written as integers, others with fractionFormat (e.g. "%.3f").
local function jsonWriter(fractionFormat)
  local function toJson(v)
    local kind = type(v)
    if kind == "number" then
      if v ~= v or v == math.huge or v == -math.huge then return "0" end
      if v == math.floor(v) and math.abs(v) < 1e15 then return string.format("%d", v) end
      return string.format(fractionFormat, v)
    elseif kind == "boolean" then
      return v and "true" or "false"
    elseif kind == "string" then
      return '"' .. v:gsub('[%c"\\]', function(c) return string.format("\\u%04x", c:byte()) end) .. '"'
    elseif kind == "table" then
      local parts = {}
      if v[1] ~= nil then
        for i = 1, #v do parts[i] = toJson(v[i]) end
        return "[" .. table.concat(parts, ",") .. "]"
      end
      local keys = {}
      for k in pairs(v) do keys[#keys + 1] = tostring(k) end
      table.sort(keys)
      for _, k in ipairs(keys) do
        local value = v[k]
        if value == nil then value = v[tonumber(k)] end
        parts[#parts + 1] = toJson(k) .. ":" .. toJson(value)
      end
      return "{" .. table.concat(parts, ",") .. "}"
    end
    return "null"
  end
  return toJson
end

