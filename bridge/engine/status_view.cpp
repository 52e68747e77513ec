#include "bridge/engine/status_view.hpp"

#include <fmt/format.h>

#include "bridge/engine/engine.hpp"

namespace hilgate::engine {

namespace {
const char* colour(validate::Health h) {
    switch (h) {
        case validate::Health::ok: return "\x1b[32m";
        case validate::Health::suspect: return "\x1b[33m";
        case validate::Health::failed: return "\x1b[31m";
    }
    return "";
}
}  // namespace

std::string status_table(const Engine& e) {
    std::string out = fmt::format("\x1b[1mhilgate  bench {}  t = {:8.1f} s", e.config().bench.name, e.now_s());
    if (e.config().bench.duration_s > 0) out += fmt::format(" / {:.0f} s", e.config().bench.duration_s);
    out += fmt::format("   model steps {}  late ticks {}  held for buses {}\x1b[0m\n\n", e.model_steps(), e.late_ticks(),
                       e.held_ticks());
    out += fmt::format("{:<26} {:>12} {:>12} {:>10} {:>8} {:>9} {:>8}  {:<8} {}\n", "parameter", "measured",
                       "reference", "residual", "sigma", "ratio", "samples", "health", "why / out");
    for (const auto& c : e.channels()) {
        const auto& v = c.validator();
        const auto& d = c.last_decision();
        std::string why = validate::reasons_text(v.reasons());
        if (d.substituted) why += why.empty() ? "substituted" : " substituted";
        out += fmt::format("{:<26} {:>12.3f} {:>12.3f} {:>10.3f} {:>8.3f} {:>9.3f} {:>8}  {}{:<8}\x1b[0m {}\n",
                           c.config().name, c.last_measured(), c.last_expected(), v.residual(), c.last_sigma(),
                           v.filtered_ratio(), v.counters().samples, colour(v.health()), validate::to_string(v.health()),
                           why);
    }
    out += fmt::format("\n{:<16} {:>10} {:>10} {:>10} {:>8} {:>8} {:>8} {:>8} {:>8}\n", "bus", "words in", "words out",
                       "emulated", "framing", "parity", "unknown", "dropped", "range");
    for (const auto& p : e.a429_ports()) {
        const auto& c = p->counters();
        const auto& f = p->framer_counters();
        out += fmt::format("{:<16} {:>10} {:>10} {:>10} {:>8} {:>8} {:>8} {:>8} {:>8}\n", p->config().name, c.words_in,
                           c.words_out, c.emulated_out, f.framing_errors, f.parity_errors, c.unknown_labels,
                           c.write_drops, c.out_of_range);
    }
    for (const auto& m : e.modbus_servers()) {
        const auto c = m->server_counters();
        out += fmt::format("{:<16} Modbus: {} values set, {} errors; {} requests, {} exceptions, {} clients now, {} bad frames\n",
                           m->config().name, m->counters().values_set, m->counters().set_errors, c.requests,
                           c.exceptions, c.clients_now, c.bad_frames);
    }
    for (const auto& p : e.a429_ports()) {
        if (p->readback_fd() < 0) continue;
        const auto& r = p->readback();
        out += fmt::format("{:<16} system-under-test view: {} words, {} normal, {} flagged NCD/FW/test, {} parity, {} framing\n",
                           p->config().name, r.words, r.normal, r.flagged, r.parity_errors, r.framing_errors);
    }
    return out;
}

std::string status_line(const Engine& e) {
    std::size_t ok = 0, suspect = 0, failed = 0;
    for (const auto& c : e.channels()) {
        switch (c.validator().health()) {
            case validate::Health::ok: ++ok; break;
            case validate::Health::suspect: ++suspect; break;
            case validate::Health::failed: ++failed; break;
        }
    }
    std::uint64_t in = 0, out = 0;
    for (const auto& p : e.a429_ports()) in += p->counters().words_in, out += p->counters().words_out;
    return fmt::format("t={:7.1f}s  parameters OK {} SUSPECT {} FAILED {}  words in {} out {}", e.now_s(), ok, suspect,
                       failed, in, out);
}

}  // namespace hilgate::engine
