-- companion_watchdog.lua: a watchdog on the autopilot for the soaring companion (issue 24).
--
-- The companion flies ArduPlane in GUIDED by SET_ATTITUDE_TARGET at 50 Hz. If it dies (a crash,
-- kill -9, a cut serial link), ArduPlane keeps flying the last attitude it was sent for its
-- fixed 3 s GUIDED timeout: in a dynamic-soaring loop that can be a 50 deg bank 2 m above the
-- sea. This script watches the companion's SET_ATTITUDE_TARGET messages itself. While the
-- vehicle is armed and in GUIDED, a gap longer than CWD_TIMEOUT switches it to the mode
-- CWD_MODE (FBWA by default: wings level). When setpoints come again (CWD_RESUME of them, each
-- within CWD_TIMEOUT of the one before) it hands the vehicle back to GUIDED. Anybody else's
-- mode change (a pilot, the ground station, the companion handing back at its own exit)
-- disarms the watchdog until the vehicle is in GUIDED with setpoints again.
--
-- Install: copy this file to the autopilot's scripts folder (APM/scripts on the SD card; in
-- SITL, scripts/ under the directory ArduPlane runs in), set SCR_ENABLE 1 and reboot. The
-- CWD_ parameters appear after that boot. docs/arduplane.md, "A watchdog on the autopilot".
--
-- Written for the project from ArduPilot's scripting bindings (AP_Scripting docs.lua):
-- mavlink:init / register_rx_msgid / receive_chan, vehicle:get_mode / set_mode, param tables.

local PARAM_TABLE_KEY = 87
local PARAM_PREFIX = "CWD_"
local SET_ATTITUDE_TARGET = 82
local MODE_GUIDED = 15
local PERIOD_MS = 20

assert(param:add_table(PARAM_TABLE_KEY, PARAM_PREFIX, 4), "companion_watchdog: cannot add the CWD_ table")
assert(param:add_param(PARAM_TABLE_KEY, 1, "ENABLE", 1), "companion_watchdog: CWD_ENABLE")
assert(param:add_param(PARAM_TABLE_KEY, 2, "TIMEOUT", 0.3), "companion_watchdog: CWD_TIMEOUT")
assert(param:add_param(PARAM_TABLE_KEY, 3, "MODE", 5), "companion_watchdog: CWD_MODE")
assert(param:add_param(PARAM_TABLE_KEY, 4, "RESUME", 5), "companion_watchdog: CWD_RESUME")

local p_enable = Parameter(PARAM_PREFIX .. "ENABLE")
local p_timeout = Parameter(PARAM_PREFIX .. "TIMEOUT")
local p_mode = Parameter(PARAM_PREFIX .. "MODE")
local p_resume = Parameter(PARAM_PREFIX .. "RESUME")

mavlink:init(20, 1)  -- a queue of 20 messages, one message id
mavlink:register_rx_msgid(SET_ATTITUDE_TARGET)

local last_setpoint_ms = nil   -- when the latest SET_ATTITUDE_TARGET was read
local watching = false         -- in GUIDED with the companion's setpoints coming
local tripped = false          -- the watchdog switched to CWD_MODE and waits for the companion
local resumed = 0              -- setpoints in a row since the trip

local function drain(now_ms, timeout_ms)
  while true do
    local msg = mavlink:receive_chan()
    if not msg then
      return
    end
    if tripped then
      if last_setpoint_ms ~= nil and now_ms - last_setpoint_ms <= timeout_ms then
        resumed = resumed + 1
      else
        resumed = 1
      end
    end
    last_setpoint_ms = now_ms
  end
end

local function update()
  local now_ms = millis():tofloat()
  local timeout_ms = 1000.0 * p_timeout:get()
  drain(now_ms, timeout_ms)
  if p_enable:get() <= 0 or not arming:is_armed() then
    watching, tripped = false, false
    return update, PERIOD_MS
  end
  local mode = vehicle:get_mode()
  local fresh = last_setpoint_ms ~= nil and now_ms - last_setpoint_ms <= timeout_ms
  if tripped then
    if mode ~= p_mode:get() then
      -- somebody else chose a mode (the restarted companion took GUIDED itself, or a pilot)
      tripped, watching = false, mode == MODE_GUIDED and fresh
    elseif fresh and resumed >= p_resume:get() then
      if vehicle:set_mode(MODE_GUIDED) then
        gcs:send_text(5, string.format("companion watchdog: setpoints again, back to GUIDED"))
        tripped, watching = false, true
      end
    end
  elseif mode == MODE_GUIDED then
    if fresh then
      watching = true
    elseif watching then
      local gap = last_setpoint_ms and (now_ms - last_setpoint_ms) / 1000.0 or 0.0
      if vehicle:set_mode(math.floor(p_mode:get())) then
        gcs:send_text(4, string.format("companion watchdog: no setpoint for %.2f s, mode %d", gap,
                                       math.floor(p_mode:get())))
        tripped, watching, resumed = true, false, 0
      end
    end
  else
    watching = false
  end
  return update, PERIOD_MS
end

gcs:send_text(6, "companion watchdog: loaded")
return update, PERIOD_MS
