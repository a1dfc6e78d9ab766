-- wrk_render.lua POSES_FILE - GET /render of poses drawn at random from a file of query strings
-- (one valid pose per line); prints one RESULT line for wrk_render.sh to read.
local counter = 0
function setup(thread)
  counter = counter + 1
  thread:set("seed", counter)
end

local poses = {}
function init(args)
  for line in io.lines(args[1]) do poses[#poses + 1] = line end
  math.randomseed(1000 + (seed or 0))
end

function request()
  return wrk.format("GET", "/render?" .. poses[math.random(#poses)])
end

function done(summary, latency, requests)
  local e = summary.errors
  io.write(string.format(
    "RESULT requests=%d rps=%.0f p50_ms=%.3f p99_ms=%.3f max_ms=%.3f errors=%d " ..
    "(connect %d, read %d, write %d, timeout %d, status %d)\n",
    summary.requests, summary.requests / (summary.duration / 1e6),
    latency:percentile(50) / 1000, latency:percentile(99) / 1000, latency.max / 1000,
    e.connect + e.read + e.write + e.timeout + e.status,
    e.connect, e.read, e.write, e.timeout, e.status))
end
