// `hilgate monitor can IFACE`: a live per-identifier table of a SocketCAN bus, optionally decoded as
// CANaerospace and/or through a DBC file, optionally recorded in candump log format.
#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "bridge/cli/command.hpp"
#include "drivers/can/candump_log.hpp"
#include "drivers/can/dbc.hpp"
#include "drivers/can/id_table.hpp"
#include "drivers/socketcan/socketcan_bus.hpp"

namespace hilgate::cli {

std::string monitor_can_manual() {
    return R"(hilgate monitor can - live table of a CAN bus

SYNOPSIS
  hilgate monitor can IFACE [--canaerospace] [--dbc FILE] [--json] [--duration S] [--interval S] [--log FILE]

DESCRIPTION
  Opens the SocketCAN interface IFACE (can0, vcan0, ...; CAN FD frames are accepted) and shows one row per
  identifier: count, rate over the last refresh, DLC, the last payload, and the last decoded values.
  --canaerospace decodes every 11-bit frame as CANaerospace (node id, data type, service and message code,
  big-endian data), names standard identifiers (300-339 flight state, 1036-1074 navigation) with their units,
  and counts per id the frames lost or repeated according to the rolling message code, and frames that do not
  decode. --dbc decodes the messages a DBC file defines (BO_/SG_/VAL_, multiplexing). Below the table: the
  bus state (error-active/-warning/-passive/bus-off from error frames), error-frame classes and the frames
  the kernel dropped before hilgate read them. On a terminal the table refreshes in place; otherwise it is
  printed every interval. --json prints one JSON object per refresh instead ({"t_s", "interface", "state",
  "counters", "ids": [...]}), the last one with "final": true.
  --log writes every frame as candump -l does ("(sec.usec) IFACE ID#DATA"), with the kernel's receive
  timestamps, so canplayer can replay it.
  This kernel must offer SocketCAN: without it (socket(AF_CAN) fails) the command says so and exits 2.

OPTIONS
  IFACE            SocketCAN interface
  --canaerospace   decode as CANaerospace
  --dbc FILE       decode with this DBC file (errors: FILE:LINE: message, exit 2)
  --json           JSON lines instead of a table
  --duration S     stop after S seconds and print the final table (default: until SIGINT/SIGTERM)
  --interval S     refresh period (default 1)
  --log FILE       record every frame in candump log format

EXAMPLES
  hilgate monitor can vcan0 --canaerospace
  hilgate monitor can can0 --dbc adc.dbc --json --duration 10 | jq .
  hilgate monitor can vcan0 --log bench.log --duration 60 && canplayer -I bench.log

EXIT CODES
  0 done, 2 bad options, no CAN in this kernel, or the interface cannot be opened
)";
}

namespace {

using nlohmann::ordered_json;
std::atomic<bool> g_stop{false};
void on_signal(int) {
    g_stop = true;
}

std::int64_t realtime_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
}

std::string hex(const can::CanFrame& f) {
    std::string s;
    for (std::size_t i = 0; i < f.len && !f.rtr; ++i) s += fmt::format("{:02X}", f.data[i]);
    return f.rtr ? "R" : s;
}

std::string id_text(const can::IdRow& r) {
    return r.extended ? fmt::format("{:08X}", r.id) : fmt::format("{:03X}", r.id);
}

// name -> value (and unit) of what the row decoded.
ordered_json values_json(const can::IdRow& r) {
    ordered_json v = ordered_json::object();
    if (r.canas_valid && r.canas_value) {
        const auto& value = *r.canas_value;
        const std::string name = r.parameter ? std::string(r.parameter->name) : fmt::format("canas_{}", r.id);
        if (value.count == 1)
            v[name] = value.element[0];
        else
            v[name] = std::vector<double>(value.element.begin(), value.element.begin() + value.count);
    }
    if (r.message)
        for (std::size_t i = 0; i < r.signals.size(); ++i)
            if (r.signals[i].present) v[r.message->signals[i].name] = r.signals[i].value;
    return v;
}

ordered_json row_json(const can::IdRow& r, bool canaerospace) {
    ordered_json j;
    j["id"] = id_text(r);
    j["extended"] = r.extended;
    j["count"] = r.count;
    j["rate_hz"] = r.rate_hz;
    j["dlc"] = r.last.len;
    j["fd"] = r.last.fd;
    j["data"] = hex(r.last);
    j["values"] = values_json(r);
    if (r.parameter) j["unit"] = r.parameter->unit;
    if (canaerospace) {
        j["node_id"] = r.canas_valid ? ordered_json(r.canas_message.node_id) : ordered_json(nullptr);
        j["data_type"] = r.canas_valid ? ordered_json(r.canas_message.data_type) : ordered_json(nullptr);
        j["message_code"] =
            r.canas_valid ? ordered_json(r.canas_message.message_code) : ordered_json(nullptr);
        j["lost"] = r.canas_lost;
        j["repeated"] = r.canas_repeated;
        j["decode_errors"] = r.decode_errors;
    }
    return j;
}

ordered_json counters_json(const can::CanBus& bus) {
    const auto& c = bus.counters();
    return {{"rx_frames", c.rx_frames},
            {"rx_dropped", c.rx_dropped},
            {"error_frames", c.errors.error_frames},
            {"bus_off", c.errors.bus_off},
            {"error_passive", c.errors.error_passive},
            {"error_warning", c.errors.error_warning},
            {"restarts", c.errors.restarts},
            {"controller_overflow", c.errors.controller_overflow},
            {"protocol_errors", c.errors.protocol_errors},
            {"no_ack", c.errors.no_ack}};
}

struct Options {
    std::string interface, dbc, log;
    bool canaerospace = false, json = false;
    double duration_s = 0, interval_s = 1;
};

void print_table(const Options& o, const can::IdTable& table, const can::CanBus& bus, double t_s,
                 bool final) {
    if (o.json) {
        ordered_json j{{"t_s", t_s}, {"interface", o.interface}, {"state", can::to_string(bus.state())}};
        j["counters"] = counters_json(bus);
        j["ids"] = ordered_json::array();
        for (const auto& [key, row] : table.rows()) j["ids"].push_back(row_json(row, o.canaerospace));
        if (final) j["final"] = true;
        std::cout << j.dump() << '\n' << std::flush;
        return;
    }
    if (isatty(STDOUT_FILENO) && !final) std::cout << "\x1b[H\x1b[2J";
    std::cout << fmt::format("{}  t={:.1f}s  state={}  frames={}  kernel-dropped={}\n", o.interface, t_s,
                             can::to_string(bus.state()), table.frames(), bus.counters().rx_dropped);
    std::cout << fmt::format("{:>8} {:>9} {:>9} {:>3}  {:<16} {:>5} {:>5}  {}\n", "ID", "COUNT", "RATE_HZ",
                             "DLC", "DATA", "LOST", "REP", "VALUES");
    for (const auto& [key, r] : table.rows()) {
        std::string values;
        const ordered_json decoded = values_json(r);
        for (const auto& [name, v] : decoded.items()) values += fmt::format("{}={} ", name, v.dump());
        if (r.parameter) values += r.parameter->unit;
        std::cout << fmt::format("{:>8} {:>9} {:>9.1f} {:>3}  {:<16} {:>5} {:>5}  {}\n", id_text(r), r.count,
                                 r.rate_hz, r.last.len, hex(r.last).substr(0, 16), r.canas_lost,
                                 r.canas_repeated, values);
    }
    const auto& e = bus.counters().errors;
    std::cout << fmt::format("error frames {}  bus-off {}  passive {}  warning {}  restarts {}\n",
                             e.error_frames, e.bus_off, e.error_passive, e.error_warning, e.restarts)
              << std::flush;
}

int monitor(const Options& o, const can::SignalMap* map) {
    if (!can::kernel_has_can())
        throw UsageError(
            "this kernel has no SocketCAN (socket(AF_CAN) fails); load can/can-raw or use the VM in "
            "tests/vm");
    auto bus = can::SocketCanBus::open(o.interface, can::SocketCanSettings{.receive_buffer_bytes = 1 << 21});
    if (!bus)
        throw UsageError(fmt::format("cannot open {}: {} ({})", o.interface, can::to_string(bus.error().code),
                                     std::strerror(bus.error().os_errno)));
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> log(nullptr, std::fclose);
    if (!o.log.empty()) {
        log.reset(std::fopen(o.log.c_str(), "w"));
        if (!log) throw UsageError(fmt::format("cannot write {}: {}", o.log, std::strerror(errno)));
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    can::IdTable table(map, o.canaerospace);
    const std::int64_t start = realtime_ns();
    const auto interval_ns = static_cast<std::int64_t>(o.interval_s * 1e9);
    const std::int64_t end =
        o.duration_s > 0 ? start + static_cast<std::int64_t>(o.duration_s * 1e9) : INT64_MAX;
    std::int64_t next_print = start + interval_ns;
    table.refresh(start);
    can::LogLineBuffer line;
    while (!g_stop) {
        const std::int64_t now = realtime_ns();
        if (now >= end) break;
        if (now >= next_print) {
            table.refresh(now);
            print_table(o, table, **bus, static_cast<double>(now - start) * 1e-9, false);
            if (log) std::fflush(log.get());
            next_print += interval_ns;
        }
        pollfd p{(*bus)->fd(), POLLIN, 0};
        const auto wait_ns = std::min(next_print, end) - now;
        ::poll(&p, 1, static_cast<int>(std::max<std::int64_t>(wait_ns / 1'000'000, 1)));
        can::CanFrame f;
        for (;;) {
            auto got = (*bus)->receive(f);
            if (!got) throw UsageError(fmt::format("{}: {}", o.interface, can::to_string(got.error().code)));
            if (!*got) break;
            table.add(f);
            if (log) {
                const auto text = can::format_log_line(f, o.interface, line);
                std::fwrite(text.data(), 1, text.size(), log.get());
                std::fputc('\n', log.get());
            }
        }
    }
    const std::int64_t now = realtime_ns();
    table.refresh(now);
    print_table(o, table, **bus, static_cast<double>(now - start) * 1e-9, true);
    return 0;
}

}  // namespace

int run_monitor_can(int argc, char** argv) {
    const std::string manual = monitor_can_manual();
    CLI::App app{"hilgate monitor can"};
    Options o;
    app.add_option("IFACE", o.interface)->required();
    app.add_flag("--canaerospace", o.canaerospace);
    app.add_option("--dbc", o.dbc);
    app.add_flag("--json", o.json);
    app.add_option("--duration", o.duration_s)->check(CLI::NonNegativeNumber);
    app.add_option("--interval", o.interval_s)->check(CLI::PositiveNumber);
    app.add_option("--log", o.log);
    if (!parse(app, argc, argv, manual)) return 0;
    std::optional<can::SignalMap> map;
    if (!o.dbc.empty()) {
        auto loaded = can::load_dbc(o.dbc);
        if (!loaded) throw UsageError(loaded.error());
        map = std::move(*loaded);
    }
    return monitor(o, map ? &*map : nullptr);
}

}  // namespace hilgate::cli
