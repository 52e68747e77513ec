#include "drivers/sched/cpu_list.hpp"

#include <algorithm>
#include <charconv>

namespace hilgate::sched {

namespace {

std::string_view trim(std::string_view s) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    return s;
}

// A whole CPU number, 0..kMaxCpu.
bool parse_cpu(std::string_view s, int& cpu) {
    s = trim(s);
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), cpu);
    return !s.empty() && ec == std::errc{} && end == s.data() + s.size() && cpu >= 0 && cpu <= kMaxCpu;
}

}  // namespace

tl::expected<std::vector<int>, std::string> parse_cpu_list(std::string_view text) {
    std::vector<int> cpus;
    if (trim(text).empty())
        return tl::unexpected(std::string("an empty CPU list (leave the key out for any CPU)"));
    for (std::size_t start = 0; start <= text.size();) {
        const std::size_t comma = std::min(text.find(',', start), text.size());
        const std::string_view part = text.substr(start, comma - start);
        const std::size_t dash = part.find('-');
        int first = 0, last = 0;
        bool ok = false;
        if (dash == std::string_view::npos) {
            ok = parse_cpu(part, first);
            last = first;
        } else {
            ok = parse_cpu(part.substr(0, dash), first) && parse_cpu(part.substr(dash + 1), last) && first <= last;
        }
        if (!ok)
            return tl::unexpected("'" + std::string(trim(part)) + "' is not a CPU (0-" +
                                  std::to_string(kMaxCpu) + ") or a range like 2-3");
        for (int c = first; c <= last; ++c) cpus.push_back(c);
        start = comma + 1;
    }
    std::sort(cpus.begin(), cpus.end());
    cpus.erase(std::unique(cpus.begin(), cpus.end()), cpus.end());
    return cpus;
}

std::string to_cpu_list(std::span<const int> cpus) {
    std::string out;
    for (std::size_t i = 0; i < cpus.size();) {
        std::size_t j = i;
        while (j + 1 < cpus.size() && cpus[j + 1] == cpus[j] + 1) ++j;
        if (!out.empty()) out += ',';
        out += std::to_string(cpus[i]);
        if (j > i) out += "-" + std::to_string(cpus[j]);
        i = j + 1;
    }
    return out;
}

}  // namespace hilgate::sched
