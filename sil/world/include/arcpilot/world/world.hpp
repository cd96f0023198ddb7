// Everything of the world model.
#pragma once

#include "arcpilot/tools/rng.hpp"
#include "arcpilot/world/episode.hpp"
#include "arcpilot/world/generator.hpp"
#include "arcpilot/world/geometry.hpp"
#include "arcpilot/world/kinematics.hpp"
#include "arcpilot/world/layout.hpp"
#include "arcpilot/world/scenario.hpp"
#include "arcpilot/world/sensors.hpp"
#include "arcpilot/world/start.hpp"
#include "arcpilot/world/target.hpp"
#include "arcpilot/world/world_config.hpp"
