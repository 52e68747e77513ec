// Fuzzes the CPU-list parser of the [bench] thread placement keys: a list it accepts is ascending, each CPU
// once and in range, and writes back to a list that parses to the same CPUs.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "drivers/sched/cpu_list.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const auto cpus = hilgate::sched::parse_cpu_list(text);
    if (!cpus) return 0;
    for (std::size_t i = 0; i < cpus->size(); ++i)
        if ((*cpus)[i] < 0 || (*cpus)[i] > hilgate::sched::kMaxCpu || (i && (*cpus)[i] <= (*cpus)[i - 1]))
            __builtin_trap();
    const auto again = hilgate::sched::parse_cpu_list(hilgate::sched::to_cpu_list(*cpus));
    if (!again || *again != *cpus) __builtin_trap();
    return 0;
}
