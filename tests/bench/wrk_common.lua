-- wrk_common.lua - what the wrk scripts share: a seed per thread, and one RESULT line that
-- wrk_lib.sh's callers read. Loaded with dofile() from the scripts' own directory.
local M = {}
local counter = 0

function M.setup(thread)
  counter = counter + 1
  thread:set("seed", counter)
end

function M.done(summary, latency, requests)
  local e = summary.errors
  io.write(string.format(
    "RESULT requests=%d rps=%.1f p50_ms=%.3f p99_ms=%.3f max_ms=%.3f errors=%d " ..
    "(connect %d, read %d, write %d, timeout %d, status %d)\n",
    summary.requests, summary.requests / (summary.duration / 1e6),
    latency:percentile(50) / 1000, latency:percentile(99) / 1000, latency.max / 1000,
    e.connect + e.read + e.write + e.timeout + e.status,
    e.connect, e.read, e.write, e.timeout, e.status))
end

return M
