#pragma once
// The live status of a running engine as text: per parameter value, reference, residual, ratio, health; bus
// counters. `table` is the full-screen view for a terminal, `line` a one-line heartbeat for logs.
#include <string>

namespace hilgate::engine {

class Engine;

std::string status_table(const Engine& engine);
std::string status_line(const Engine& engine);
// What was republished in place of FAILED measurements, per parameter (empty when nothing was).
std::string substitutions_text(const Engine& engine);

}  // namespace hilgate::engine
