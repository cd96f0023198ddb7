// Everything the firmware needs from a platform.
#pragma once

#include "arcpilot/hal/can.hpp"
#include "arcpilot/hal/clock.hpp"
#include "arcpilot/hal/log.hpp"
#include "arcpilot/hal/weight_storage.hpp"
