#pragma once
/// The three algorithms as protocols: the sensor, robot and planner agents, each an event-driven
/// state machine over AgentContext (no DDS, no wall clock). The same classes run in the
/// in-process simulator and inside the DDS processes. One header for the lot; each class has its own.

#include "core/protocols/network_plan.h"
#include "core/protocols/parallel_sensor_agent.h"
#include "core/protocols/planner_agent.h"
#include "core/protocols/robot_agent.h"
#include "core/protocols/sensor_agent.h"
