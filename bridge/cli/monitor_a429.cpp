// `hilgate monitor a429 PORT`: a live table of what a serial ARINC-429 converter receives.
#include <fmt/format.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <iostream>
#include <nlohmann/json.hpp>

#include "bridge/a429/monitor_table.hpp"
#include "bridge/a429/tool_support.hpp"
#include "bridge/cli/command.hpp"
#include "drivers/serial/reconnecting_stream.hpp"

namespace hilgate::cli {

std::string monitor_a429_manual() {
    return R"(hilgate monitor a429 - live table of a serial ARINC-429 converter

SYNOPSIS
  hilgate monitor a429 PORT --framing F [--labels FILE] [--equipment E] [--json] [--duration S]
                       [--interval S] [--gap-ms MS] [--label-order wire|readable] [--byte-order le|be]
                       [--baud N] [--format 8N1] [--flow none|rtscts|xonxoff] [--backend auto|libserialport|termios]

DESCRIPTION
  Reads PORT (a real port, a udev symlink, or a pty), decodes the converter's framing and shows one row per
  (channel, label, SDI): count, rate over the last refresh, min/max interval between words over the run,
  the label database's interval limits and a status, the last value in engineering units, SSM and parity
  errors. Below the table: the framer's counters (words, framing errors, parity errors, garbage bytes,
  overruns) and the port's disconnects/reopens. On a terminal the table refreshes in place (ANSI); otherwise
  it is printed every interval; --json prints one JSON object per row per refresh, then a status object.
  Status: ok; too_fast (an interval below the label's min); late (an interval above its max during the last
  refresh); stale (nothing for longer than the max now); - (no limits in the database). Limits have 10 %
  slack. Intervals use the converter's timestamps when the framing has them (cobs, ascii with timestamps),
  else the host receive time, which is only as fine as the port delivers bytes (a USB adapter's latency
  timer batches words).
  A port that vanishes (hot-unplug) is reopened with backoff; the table goes on.
  The raw framings have no sync but silence: a partial word is dropped after --gap-ms of quiet.

OPTIONS
  PORT                serial port path
  --framing F         cobs | sync7 | ascii | raw-le | raw-be
  --labels FILE       label database (default: the built-in one)
  --equipment E       use this equipment's definitions (default: the first definition of each label)
  --json              JSON lines instead of a table
  --duration S        stop after S seconds and print the final table (default: until SIGINT/SIGTERM)
  --interval S        refresh period (default 1)
  --gap-ms MS         inter-byte silence that ends a frame for the raw and sync7 framings (default 5)
  --label-order O, --byte-order B, --baud N, --format F, --flow F, --backend B   as for `emulate a429`

EXAMPLES
  hilgate monitor a429 /dev/hilgate/a429-rx --framing cobs --baud 2000000
  hilgate monitor a429 /tmp/adc429 --framing cobs --json --duration 10 | jq .

EXIT CODES
  0 done, 2 bad options or port
)";
}

namespace {

using nlohmann::ordered_json;

ordered_json maybe(const std::optional<double>& v) {
    return v ? ordered_json(*v) : ordered_json(nullptr);
}

ordered_json row_json(const a429::MonitorRow& r, double t_s) {
    ordered_json j;
    j["t_s"] = t_s;
    j["channel"] = r.key.channel;
    j["label"] = a429::format_label(r.key.label);
    j["sdi"] = r.key.sdi < 0 ? ordered_json(nullptr) : ordered_json(r.key.sdi);
    j["name"] = r.def ? ordered_json(r.def->name) : ordered_json(nullptr);
    j["count"] = r.count;
    j["rate_hz"] = r.rate_hz;
    j["min_interval_ms"] = maybe(r.min_interval_ms);
    j["max_interval_ms"] = maybe(r.max_interval_ms);
    j["limit_min_ms"] = r.def ? ordered_json(r.def->min_interval_ms) : ordered_json(nullptr);
    j["limit_max_ms"] = r.def ? ordered_json(r.def->max_interval_ms) : ordered_json(nullptr);
    j["status"] = a429::to_string(r.status);
    j["value"] = maybe(r.last.value);
    j["unit"] = r.def ? ordered_json(r.def->unit) : ordered_json(nullptr);
    j["ssm"] = r.last.ssm;
    j["ssm_meaning"] =
        r.last.ssm_meaning ? ordered_json(a429::to_string(*r.last.ssm_meaning)) : ordered_json(nullptr);
    j["parity_errors"] = r.parity_errors;
    j["word"] = a429::format_word(r.last.word);
    return j;
}

std::string ms(const std::optional<double>& v) {
    return v ? fmt::format("{:.1f}", *v) : "-";
}

std::string table_text(const std::vector<a429::MonitorRow>& rows) {
    std::string out = fmt::format(
        "{:>2} {:>5} {:>3} {:<30} {:>9} {:>8} {:>8} {:>8} {:>13} {:<8} {:>14} {:<7} {:<16} {:>6}\n", "CH",
        "LABEL", "SDI", "NAME", "COUNT", "RATE_HZ", "MIN_MS", "MAX_MS", "LIMITS_MS", "STATUS", "VALUE",
        "UNIT", "SSM", "PAR_ER");
    for (const auto& r : rows) {
        const std::string limits =
            r.def ? fmt::format("{:g}-{:g}", r.def->min_interval_ms, r.def->max_interval_ms) : "-";
        const std::string value = r.last.value ? fmt::format("{:.6g}", *r.last.value) : "-";
        const std::string ssm = r.last.ssm_meaning
                                    ? fmt::format("{} {}", r.last.ssm, a429::to_string(*r.last.ssm_meaning))
                                    : std::to_string(r.last.ssm);
        out += fmt::format(
            "{:>2} {:>5} {:>3} {:<30} {:>9} {:>8.1f} {:>8} {:>8} {:>13} {:<8} {:>14} {:<7} {:<16} {:>6}\n",
            r.key.channel, a429::format_label(r.key.label),
            r.key.sdi < 0 ? std::string("-") : std::to_string(r.key.sdi),
            r.def ? r.def->name : std::string("?"), r.count, r.rate_hz, ms(r.min_interval_ms),
            ms(r.max_interval_ms), limits, a429::to_string(r.status), value,
            r.def ? r.def->unit : std::string(), ssm, r.parity_errors);
    }
    return out;
}

struct Printer {
    bool json = false;
    bool terminal = false;
    void print(const std::vector<a429::MonitorRow>& rows, double t_s, const a429::FramerCounters& f,
               const serial::ReconnectCounters& p, bool connected) const {
        if (json) {
            for (const auto& r : rows) std::cout << row_json(r, t_s).dump() << '\n';
            ordered_json s{{"t_s", t_s},
                           {"framer",
                            {{"words", f.words},
                             {"framing_errors", f.framing_errors},
                             {"parity_errors", f.parity_errors},
                             {"garbage_bytes", f.garbage_bytes},
                             {"overruns", f.overruns}}},
                           {"port",
                            {{"connected", connected},
                             {"disconnects", p.disconnects},
                             {"reopens", p.reopens},
                             {"failed_opens", p.failed_opens}}}};
            std::cout << s.dump() << std::endl;
            return;
        }
        std::string out = terminal ? "\x1b[H\x1b[2J" : fmt::format("--- t = {:.1f} s\n", t_s);
        out += table_text(rows);
        out += fmt::format(
            "framer: {} words, {} framing errors, {} parity errors, {} garbage bytes, {} overruns | "
            "port: {}, {} disconnects, {} reopens\n",
            f.words, f.framing_errors, f.parity_errors, f.garbage_bytes, f.overruns,
            connected ? "connected" : "away", p.disconnects, p.reopens);
        std::cout << out << std::flush;
    }
};

struct TableSink final : a429::WordSink {
    a429::MonitorTable& table;
    std::int64_t now_us = 0;
    explicit TableSink(a429::MonitorTable& t) : table(t) {}
    void on_word(const a429::ReceivedWord& w) override { table.add(w, now_us); }
};

std::int64_t since_us(serial::Clock::time_point start) {
    return std::chrono::duration_cast<std::chrono::microseconds>(serial::Clock::now() - start).count();
}

}  // namespace

int run_monitor_a429(int argc, char** argv) {
    CLI::App app{"live table of a serial ARINC-429 converter", "hilgate monitor a429"};
    a429::PortOptions port_options;
    port_options.add_to(app);
    std::string path, labels_file, equipment;
    bool json = false;
    double duration_s = 0, interval_s = 1;
    int gap_ms = 5;
    app.add_option("PORT", path)->required();
    app.add_option("--labels", labels_file);
    app.add_option("--equipment", equipment);
    app.add_flag("--json", json);
    app.add_option("--duration", duration_s);
    app.add_option("--interval", interval_s);
    app.add_option("--gap-ms", gap_ms);
    if (!parse(app, argc, argv, monitor_a429_manual())) return 0;
    if (duration_s < 0 || interval_s <= 0 || gap_ms < 1)
        throw UsageError("--duration >= 0, --interval > 0, --gap-ms >= 1");

    auto framer = port_options.make();
    const auto settings = port_options.settings();
    const auto backend = port_options.backend_kind();
    a429::LabelDb db = a429::LabelDb::builtin();
    if (!labels_file.empty()) {
        auto loaded = a429::LabelDb::load(labels_file);
        if (!loaded) throw UsageError(loaded.error().what());
        db = std::move(*loaded);
    }
    const auto view = db.view(equipment);
    if (!equipment.empty() && view == a429::LabelDb::View{})
        throw UsageError("no labels for equipment '" + equipment + "'");
    auto first = serial::open_serial(path, settings, backend);
    if (!first) throw UsageError(first.error().message);
    ::tcflush((*first)->fd(), TCIFLUSH);  // show live traffic, not what queued up before we started
    bool first_used = false;
    serial::ReconnectingStream port(
        path, [&]() -> tl::expected<std::unique_ptr<serial::ByteStream>, serial::IoError> {
            if (!first_used) {
                first_used = true;
                return std::move(*first);
            }
            return serial::open_serial(path, settings, backend);
        });

    a429::install_stop_signals();
    a429::MonitorTable table(view, framer->name() == "ascii" ? 32 : 31);
    TableSink sink(table);
    const Printer printer{json, !json && ::isatty(STDOUT_FILENO) != 0};
    const auto start = serial::Clock::now();
    const std::int64_t interval_us = static_cast<std::int64_t>(interval_s * 1e6);
    std::int64_t next_print_us = interval_us;
    std::int64_t last_rx_us = 0;
    bool gap_pending = false;
    std::array<std::byte, 4096> buffer{};
    for (;;) {
        std::int64_t now_us = since_us(start);
        const bool done = a429::stop_requested() ||
                          (duration_s > 0 && now_us >= static_cast<std::int64_t>(duration_s * 1e6));
        if (done || now_us >= next_print_us) {
            printer.print(table.snapshot(now_us), static_cast<double>(now_us) / 1e6, framer->counters(),
                          port.counters(), port.connected());
            next_print_us += interval_us * (1 + (now_us - next_print_us) / interval_us);
            if (done) break;
        }
        std::int64_t wait_us = next_print_us - now_us;
        if (gap_pending) wait_us = std::min<std::int64_t>(wait_us, last_rx_us + gap_ms * 1000 - now_us);
        if (duration_s > 0)
            wait_us = std::min<std::int64_t>(wait_us, static_cast<std::int64_t>(duration_s * 1e6) - now_us);
        pollfd p{port.fd(), POLLIN, 0};
        const int wait_ms = static_cast<int>(std::max<std::int64_t>(0, (wait_us + 999) / 1000));
        const int ready = port.fd() >= 0 ? ::poll(&p, 1, std::min(wait_ms, 200))
                                         : ::poll(nullptr, 0, std::min(wait_ms, 100));
        now_us = since_us(start);
        if (ready <= 0) {
            if (gap_pending && now_us - last_rx_us >= gap_ms * 1000) {
                framer->gap();
                gap_pending = false;
            }
            if (port.fd() < 0) port.poll();
            continue;
        }
        auto n = port.read(buffer);
        if (!n) throw UsageError(n.error().message);
        if (*n == 0) continue;
        sink.now_us = now_us;
        framer->feed(std::span(buffer).first(*n), sink);
        last_rx_us = now_us;
        gap_pending = true;
    }
    return 0;
}

}  // namespace hilgate::cli
