-- wrk_render.lua POSES_FILE - GET /render of poses drawn at random from a file of query strings
-- (one valid pose per line); prints one RESULT line (wrk_common.lua).
local here = debug.getinfo(1, "S").source:match("^@(.*/)") or "./"
local common = dofile(here .. "wrk_common.lua")
setup, done = common.setup, common.done

local poses = {}
function init(args)
  for line in io.lines(args[1]) do poses[#poses + 1] = line end
  math.randomseed(1000 + (seed or 0))
end

function request()
  return wrk.format("GET", "/render?" .. poses[math.random(#poses)])
end
