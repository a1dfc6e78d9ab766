-- wrk_estimate.lua IMAGES_FILE - POST /estimate with PNG photos drawn at random from a list of
-- file names (one per line); prints one RESULT line (wrk_common.lua).
local here = debug.getinfo(1, "S").source:match("^@(.*/)") or "./"
local common = dofile(here .. "wrk_common.lua")
setup, done = common.setup, common.done

local bodies = {}
function init(args)
  for name in io.lines(args[1]) do
    local f = assert(io.open(name, "rb"))
    bodies[#bodies + 1] = f:read("*a")
    f:close()
  end
  math.randomseed(2000 + (seed or 0))
end

local headers = { ["Content-Type"] = "image/png" }
function request()
  return wrk.format("POST", "/estimate", headers, bodies[math.random(#bodies)])
end
