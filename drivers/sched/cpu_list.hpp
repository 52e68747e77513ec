#pragma once
// A Linux CPU list, written as `taskset -c`, `isolcpus=` and /sys/devices/system/cpu/online write it:
// "3", "0-3", "1,3,5-7". Pure: the [bench] thread placement keys are written in it.
#include <span>
#include <string>
#include <string_view>
#include <tl/expected.hpp>
#include <vector>

namespace hilgate::sched {

inline constexpr int kMaxCpu = 1023;  // CPU_SETSIZE - 1 in glibc

// The CPUs in ascending order, each once; the error names the first part that is not a CPU or a range.
tl::expected<std::vector<int>, std::string> parse_cpu_list(std::string_view text);

// The list for ascending CPUs without duplicates, runs as ranges: {0, 1, 2, 5} -> "0-2,5", {0, 1} -> "0-1".
std::string to_cpu_list(std::span<const int> cpus);

}  // namespace hilgate::sched
