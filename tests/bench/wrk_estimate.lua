-- wrk_estimate.lua IMAGES_FILE - POST /estimate with PNG photos drawn at random from a list of
-- file names (one per line); prints one RESULT line in wrk_render.lua's format.
local counter = 0
function setup(thread)
  counter = counter + 1
  thread:set("seed", counter)
end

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

function done(summary, latency, requests)
  local e = summary.errors
  io.write(string.format(
    "RESULT requests=%d rps=%.1f p50_ms=%.3f p99_ms=%.3f max_ms=%.3f errors=%d " ..
    "(connect %d, read %d, write %d, timeout %d, status %d)\n",
    summary.requests, summary.requests / (summary.duration / 1e6),
    latency:percentile(50) / 1000, latency:percentile(99) / 1000, latency.max / 1000,
    e.connect + e.read + e.write + e.timeout + e.status,
    e.connect, e.read, e.write, e.timeout, e.status))
end
