#pragma once
// The online monitor of the embedding API: tracker samples and the robot's state in, one HALT/GO
// decision per complete tick out, and a watchdog (workcell/monitor.hpp; `hrisk monitor` runs it).

#include "workcell/monitor.hpp"

namespace hrisk {

using workcell::InputLine;
using workcell::Monitor;
using workcell::MonitorOptions;
using workcell::parse_input_line;
using workcell::parse_tracker_line;
using workcell::RobotSample;
using workcell::TickDecision;
using workcell::TrackDecision;
using workcell::TrackerSample;

}  // namespace hrisk
