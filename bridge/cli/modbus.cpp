// `hilgate modbus poll`: the gateway's Modbus client on its own, polling devices per a configuration and
// printing decoded values, per-device error counters and the poll-period jitter.
#include <fmt/format.h>
#include <poll.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <vector>

#include "bridge/cli/command.hpp"
#include "bridge/cli/modbus_support.hpp"
#include "drivers/libmodbus/poller.hpp"
#include "drivers/modbus/map_toml.hpp"

namespace hilgate::cli {

std::string modbus_manual() {
    return R"(hilgate modbus - poll Modbus devices with the gateway's client

SYNOPSIS
  hilgate modbus poll CONFIG [--duration S] [--quiet] [--write DEVICE.NAME=VALUE]...

DESCRIPTION
  Polls every [[device]] of CONFIG (TOML) on its own worker thread, as `hilgate run` does, and prints one JSON
  object per value: {"device","name","value","unit","status","exception","t_ns"} (status: ok, timeout,
  exception, crc_error, stale, decode_error; t_ns is CLOCK_MONOTONIC at the response). At the end it prints
  one JSON object per device with its counters and the poll-period jitter of each block (|interval - period|,
  p50 / p99 / max in microseconds, from the capture times), and "realtime": whether its worker runs at the
  realtime_priority asked for (a refusal is also said on stderr).
  A device table:
    [[device]]
    name = "adc"
    tcp = "127.0.0.1:502"       # or rtu = "/dev/ttyUSB0", baud = 19200, parity = "E", stop_bits = 1, rs485
    slave = 1
    map = "adc-map.toml"        # a file of [[register]] tables (relative to CONFIG), see drivers/modbus/map_toml.hpp
    period_ms = 100             # default poll period; a register's period_ms overrides it
    response_timeout_ms = 500   # byte_timeout_ms = 100, retries = 1, stale_after = 3,
                                # backoff_min_ms = 250, backoff_max_ms = 8000, write_multiple = false, max_gap = 0
    realtime_priority = 0       # SCHED_FIFO priority of the device's worker thread (needs CAP_SYS_NICE)
  Adjacent registers of one table and period are read in one request (max_gap lets a block span unmapped
  registers). Devices on the same RTU line share one worker and are polled in turn.
  A device that fails stale_after polls in a row is reported stale once, then retried with exponential backoff
  (TCP: a new connection); the other devices keep their schedule.

OPTIONS
  --duration S               stop after S seconds (default: until SIGINT/SIGTERM)
  --quiet                    print only the summary
  --write DEVICE.NAME=VALUE  write this value once at start (FC 5/6, or 15/16 with write_multiple)

EXAMPLES
  hilgate modbus poll bench-modbus.toml --duration 10
  hilgate modbus poll adc.toml --write adc.altitude_cmd_ft=35000 --duration 2 --quiet

EXIT CODES
  0 done, 2 bad options or configuration
)";
}

namespace {

struct Write {
    std::string device, name;
    double value;
};

std::vector<modbus::MapEntry> load_map(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) throw UsageError("cannot read register map " + path.string());
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    auto map = modbus::parse_register_map(text, path.string());
    if (!map) throw UsageError(map.error().what());
    return std::move(*map);
}

modbus::DeviceSettings device_from(const toml::table& t, const std::string& config) {
    modbus::DeviceSettings d;
    auto integer = [&](std::string_view key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) {
        const std::int64_t v = t[key].value_or(fallback);
        if (v < lo || v > hi)
            modbus_tool::fail_at(config, *t.get(key), fmt::format("{} must be {}..{}", key, lo, hi));
        return v;
    };
    d.name = t["name"].value_or(std::string());
    if (d.name.empty()) modbus_tool::fail_at(config, t, "device needs a name");
    if (const auto tcp = t["tcp"].value<std::string>()) {
        d.link = modbus_tool::parse_endpoint(*tcp);
    } else if (t.contains("rtu")) {
        d.link = modbus_tool::serial_from(t, config);
    } else {
        modbus_tool::fail_at(config, t, "device needs tcp = \"HOST:PORT\" or rtu = DEVICE");
    }
    d.slave = static_cast<int>(integer("slave", 1, 0, 247));
    d.period_ms = static_cast<std::uint32_t>(integer("period_ms", 100, 1, 3600000));
    d.response_timeout_ms = static_cast<std::uint32_t>(integer("response_timeout_ms", 500, 1, 60000));
    d.byte_timeout_ms = static_cast<std::uint32_t>(integer("byte_timeout_ms", 100, 1, 60000));
    d.retries = static_cast<int>(integer("retries", 1, 0, 10));
    d.stale_after = static_cast<int>(integer("stale_after", 3, 1, 1000));
    d.backoff_min_ms = static_cast<std::uint32_t>(integer("backoff_min_ms", 250, 1, 600000));
    d.backoff_max_ms = static_cast<std::uint32_t>(integer("backoff_max_ms", 8000, 1, 600000));
    d.write_multiple = t["write_multiple"].value_or(false);
    d.limits.max_gap = static_cast<std::uint16_t>(integer("max_gap", 0, 0, 124));
    d.realtime_priority = static_cast<int>(integer("realtime_priority", 0, 0, 99));
    const auto map = t["map"].value<std::string>();
    if (!map) modbus_tool::fail_at(config, t, "device needs map = \"FILE\" (a file of [[register]] tables)");
    d.map = load_map(std::filesystem::path(config).parent_path() / *map);
    return d;
}

struct Jitter {
    std::int64_t last_capture_ns = 0, last_request_ns = 0;
    std::vector<double> capture_us, request_us;  // |interval - period| of responses and of requests
    void add(std::int64_t capture, std::int64_t request, std::int64_t period) {
        auto deviation = [&](std::int64_t t, std::int64_t& last, std::vector<double>& out) {
            if (last && t - last < 2 * period) out.push_back(std::fabs(double(t - last - period)) / 1e3);
            last = t;
        };
        deviation(capture, last_capture_ns, capture_us);
        deviation(request, last_request_ns, request_us);
    }
};

std::string percentiles(std::vector<double> v) {
    if (v.empty()) return "null";
    std::sort(v.begin(), v.end());
    auto at = [&](double q) {
        return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
    };
    return fmt::format("{{\"samples\":{},\"p50_us\":{:.1f},\"p99_us\":{:.1f},\"max_us\":{:.1f}}}", v.size(),
                       at(0.5), at(0.99), v.back());
}

void print_summary(const modbus::ModbusPoller& poller,
                   std::map<std::pair<std::uint32_t, std::uint32_t>, Jitter>& jitter) {
    for (std::uint32_t i = 0; i < poller.device_count(); ++i) {
        const auto c = poller.counters(i);
        std::vector<double> capture, request;
        for (auto& [key, j] : jitter) {
            if (key.first != i) continue;
            capture.insert(capture.end(), j.capture_us.begin(), j.capture_us.end());
            request.insert(request.end(), j.request_us.begin(), j.request_us.end());
        }
        std::cout << fmt::format(
            "{{\"device\":\"{}\",\"link\":\"{}\",\"polls\":{},\"ok\":{},\"exceptions\":{},\"timeouts\":{},"
            "\"crc_errors\":{},\"other_errors\":{},\"retries\":{},\"reconnects\":{},\"connect_failures\":{},"
            "\"overruns\":{},\"queue_dropped\":{},\"writes_ok\":{},\"writes_failed\":{},\"stale\":{},"
            "\"realtime\":{},\"request_jitter\":{},\"response_jitter\":{}}}\n",
            poller.device(i).name, modbus::describe(poller.device(i).link), c.polls, c.ok, c.exceptions,
            c.timeouts, c.crc_errors, c.other_errors, c.retries, c.reconnects, c.connect_failures, c.overruns,
            c.queue_dropped, c.writes_ok, c.writes_failed, c.stale ? "true" : "false",
            c.realtime ? "true" : "false", percentiles(request), percentiles(capture));
        if (const int p = poller.device(i).realtime_priority; p > 0 && !c.realtime)
            std::cerr << "hilgate modbus poll: device '" << poller.device(i).name << "': realtime_priority " << p
                      << " was refused (SCHED_FIFO needs root or CAP_SYS_NICE): it polled at normal priority\n";
    }
}

}  // namespace

int run_modbus_poll(int argc, char** argv) {
    CLI::App app{"poll Modbus devices", "hilgate modbus poll"};
    std::string config;
    double duration_s = 0;
    bool quiet = false;
    std::vector<std::string> writes;
    app.add_option("config", config)->required();
    app.add_option("--duration", duration_s)->check(CLI::NonNegativeNumber);
    app.add_flag("--quiet", quiet);
    app.add_option("--write", writes);
    if (!parse(app, argc, argv, modbus_manual())) return 0;

    const toml::table root = modbus_tool::load_toml(config);
    const toml::array* devices = root["device"].as_array();
    if (!devices || devices->empty()) throw UsageError(config + ":1: no [[device]] tables");
    modbus::ModbusPoller poller;
    std::map<std::string, std::uint32_t> by_name;
    for (const auto& node : *devices) {
        const toml::table* t = node.as_table();
        if (!t) modbus_tool::fail_at(config, node, "each device is a table");
        auto d = device_from(*t, config);
        const std::string name = d.name;
        auto added = poller.add_device(std::move(d));
        if (!added) modbus_tool::fail_at(config, *t, added.error());
        if (!by_name.emplace(name, *added).second)
            modbus_tool::fail_at(config, *t, "duplicate device " + name);
    }
    std::vector<Write> queued;
    for (const auto& w : writes) {
        const auto dot = w.find('.'), eq = w.find('=');
        if (dot == std::string::npos || eq == std::string::npos || eq < dot)
            throw UsageError("--write wants DEVICE.NAME=VALUE, not '" + w + "'");
        Write parsed{w.substr(0, dot), w.substr(dot + 1, eq - dot - 1), 0};
        try {
            parsed.value = std::stod(w.substr(eq + 1));
        } catch (const std::exception&) {
            throw UsageError("--write: '" + w.substr(eq + 1) + "' is not a number");
        }
        if (!by_name.contains(parsed.device)) throw UsageError("--write: no device '" + parsed.device + "'");
        queued.push_back(parsed);
    }

    modbus_tool::install_stop_signals();
    poller.start();
    for (const auto& w : queued)
        if (auto r = poller.write(by_name[w.device], w.name, w.value); !r)
            throw UsageError("--write: " + r.error());

    std::map<std::pair<std::uint32_t, std::uint32_t>, Jitter>
        jitter;  // keyed by (device, first entry of a block)
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> block_period;
    for (std::uint32_t i = 0; i < poller.device_count(); ++i) {
        const auto& d = poller.device(i);
        const auto blocks = modbus::plan_blocks(d.map, d.period_ms, d.limits);
        for (const auto& b : *blocks) block_period[{i, b.entries.front()}] = b.period_ms;
    }
    const auto start = std::chrono::steady_clock::now();
    for (;;) {
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (modbus_tool::stop_requested() || (duration_s > 0 && t >= duration_s)) break;
        pollfd p{poller.fd(), POLLIN, 0};
        ::poll(&p, 1, 50);
        poller.drain([&](const modbus::PollResult& r) {
            const auto& entry = poller.device(r.device).map[r.entry];
            if (const auto it = block_period.find({r.device, r.entry});
                it != block_period.end() && r.status == modbus::Status::ok) {
                jitter[it->first].add(r.t_capture_ns, r.t_request_ns, std::int64_t{it->second} * 1'000'000);
            }
            if (quiet) return;
            std::cout << fmt::format(
                "{{\"device\":\"{}\",\"name\":\"{}\",\"value\":{},\"unit\":\"{}\",\"status\":\"{}\","
                "\"exception\":{},"
                "\"t_ns\":{}}}\n",
                poller.device(r.device).name, r.name,
                r.status == modbus::Status::ok ? fmt::format("{}", r.value) : "null", entry.unit,
                modbus::to_string(r.status), r.exception_code, r.t_capture_ns);
        });
        std::cout.flush();
    }
    poller.stop();
    print_summary(poller, jitter);
    return 0;
}

int run_modbus(int argc, char** argv) {
    if (argc >= 2 && std::string_view(argv[1]) == "poll") return run_modbus_poll(argc - 1, argv + 1);
    if (argc >= 2 && (std::string_view(argv[1]) == "--help" || std::string_view(argv[1]) == "-h")) {
        std::cout << modbus_manual();
        return 0;
    }
    throw UsageError("usage: hilgate modbus poll CONFIG [options] (see `hilgate help modbus`)");
}

}  // namespace hilgate::cli
