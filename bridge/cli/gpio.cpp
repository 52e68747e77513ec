// `hilgate gpio list|get|set|watch`: GPIO discretes on the command line, through the same backend interface
// and GpioIo logic (debounce, edges) the bridge uses.
#include <signal.h>
#include <sys/epoll.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "bridge/cli/command.hpp"
#include "bridge/gpio/gpio_io.hpp"
#include "drivers/gpiod/libgpiod_v1.hpp"

namespace hilgate::cli {

std::string gpio_manual();

namespace {

using namespace hilgate::gpio;

[[noreturn]] void fail(const GpioError& error) {
    throw UsageError(error.message);
}

template <typename T>
T take(Result<T> result) {
    if (!result) fail(result.error());
    return std::move(*result);
}

struct Common {
    std::string dev_dir = "/dev";
    bool json = false;
    void add_to(CLI::App& app) {
        app.add_option("--dev-dir", dev_dir, "directory holding gpiochipN devices (default /dev)");
        app.add_flag("--json", json, "one JSON object per line");
    }
};

std::string flags_text(const LineInfo& line) {
    std::string out = line.direction == Direction::output ? "output" : "input";
    if (line.active_low) out += " active-low";
    if (line.bias != Bias::as_is) out += " " + std::string(to_string(line.bias));
    return out;
}

nlohmann::ordered_json line_json(const LineInfo& line) {
    return {{"offset", line.offset},
            {"name", line.name.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(line.name)},
            {"consumer", line.used ? nlohmann::ordered_json(line.consumer) : nlohmann::ordered_json(nullptr)},
            {"used", line.used},
            {"direction", line.direction == Direction::output ? "output" : "input"},
            {"active_low", line.active_low},
            {"bias", to_string(line.bias)}};
}

int list(int argc, char** argv) {
    CLI::App app{"hilgate gpio list"};
    Common common;
    common.add_to(app);
    if (!parse(app, argc, argv, gpio_manual())) return 0;
    auto backend = make_libgpiod_v1_backend(common.dev_dir);
    for (const auto& info : take(backend->list_chips())) {
        auto chip = take(backend->open_chip(info.path));
        nlohmann::ordered_json lines = nlohmann::ordered_json::array();
        if (!common.json)
            std::cout << fmt::format("{} [{}] {} lines\n", info.name, info.label, info.num_lines);
        for (unsigned offset = 0; offset < info.num_lines; ++offset) {
            const auto line = take(chip->line_info(offset));
            if (common.json) {
                lines.push_back(line_json(line));
                continue;
            }
            std::cout << fmt::format("  {:>4}  {:<20} {:<22} {}\n", offset,
                                     line.name.empty() ? "-" : line.name,
                                     line.used ? "\"" + line.consumer + "\"" : "unused", flags_text(line));
        }
        if (common.json)
            std::cout << nlohmann::ordered_json{{"chip", info.name},
                                                {"label", info.label},
                                                {"path", info.path},
                                                {"lines", lines}}
                             .dump()
                      << '\n';
    }
    return 0;
}

struct LineOptions {
    bool active_low = false;
    std::string bias = "as-is";
    void add_to(CLI::App& app) {
        app.add_flag("--active-low", active_low, "values are logical: 1 = electrically low");
        app.add_option("--bias", bias, "as-is, disable, pull-up or pull-down");
    }
    Bias parsed_bias() const {
        auto b = parse_bias(bias);
        if (!b) throw UsageError(b.error());
        return *b;
    }
};

int get(int argc, char** argv) {
    CLI::App app{"hilgate gpio get"};
    Common common;
    LineOptions options;
    std::string chip_name;
    std::vector<std::string> lines;
    app.add_option("CHIP", chip_name, "chip name, label, path or number")->required();
    app.add_option("LINE", lines, "line names or offsets")->required();
    common.add_to(app);
    options.add_to(app);
    if (!parse(app, argc, argv, gpio_manual())) return 0;
    const InputSettings settings{Edge::none, options.parsed_bias(), options.active_low};
    auto backend = make_libgpiod_v1_backend(common.dev_dir);
    auto chip = take(backend->open_chip(chip_name));
    for (const auto& token : lines) {
        const unsigned offset = take(chip->find_line(token));
        auto line = take(chip->request_input(offset, settings, "hilgate-gpio-get"));
        const int value = take(line->get_value());
        if (common.json)
            std::cout << nlohmann::ordered_json{{"chip", chip->info().name},
                                                {"line", token},
                                                {"offset", offset},
                                                {"value", value}}
                             .dump()
                      << '\n';
        else
            std::cout << token << '=' << value << '\n';
    }
    return 0;
}

int set(int argc, char** argv) {
    CLI::App app{"hilgate gpio set"};
    std::string dev_dir = "/dev";
    bool active_low = false;
    std::string drive = "push-pull";
    double hold_s = 0;
    std::string chip_name;
    std::vector<std::string> assignments;
    app.add_option("CHIP", chip_name, "chip name, label, path or number")->required();
    app.add_option("LINE=VALUE", assignments, "line name or offset, = 0|1|off|on")->required();
    app.add_option("--hold", hold_s, "keep the lines driven for S seconds before releasing them");
    app.add_flag("--active-low", active_low, "values are logical: 1 = electrically low");
    app.add_option("--drive", drive, "push-pull, open-drain or open-source");
    app.add_option("--dev-dir", dev_dir, "directory holding gpiochipN devices (default /dev)");
    if (!parse(app, argc, argv, gpio_manual())) return 0;
    if (!(hold_s >= 0)) throw UsageError("--hold must be a number of seconds >= 0");
    auto parsed_drive = parse_drive(drive);
    if (!parsed_drive) throw UsageError(parsed_drive.error());
    std::vector<LineAssignment> parsed;
    for (const auto& text : assignments) {
        auto a = parse_assignment(text);
        if (!a) throw UsageError(a.error());
        parsed.push_back(*a);
    }
    auto backend = make_libgpiod_v1_backend(dev_dir);
    auto chip = take(backend->open_chip(chip_name));
    std::vector<std::unique_ptr<GpioLine>> held;
    for (const auto& a : parsed) {
        const unsigned offset = take(chip->find_line(a.line));
        const OutputSettings settings{a.value, active_low, *parsed_drive, Bias::as_is};
        held.push_back(take(chip->request_output(offset, settings, "hilgate-gpio-set")));
    }
    // A real-time wait on purpose: the lines stay requested (and driven) only while we hold them.
    if (hold_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(hold_s));
    return 0;
}

// Prints accepted edges of the watched lines (after debounce) and stops on a signal, --count or --timeout.
class WatchPrinter final : public GpioSink {
  public:
    WatchPrinter(std::string chip, bool json) : chip_(std::move(chip)), json_(json) {}
    void on_sample(const DiscreteSample& /*sample*/) override {}
    void on_trigger(const TriggerEvent& t) override {
        const int value = t.edge == Edge::rising ? 1 : 0;
        const double t_s = std::chrono::duration<double>(t.t).count();
        if (json_)
            std::cout << nlohmann::ordered_json{{"t_s", t_s},
                                                {"chip", chip_},
                                                {"line", t.parameter},
                                                {"edge", to_string(t.edge)},
                                                {"value", value}}
                             .dump()
                      << '\n';
        else
            std::cout << fmt::format("{:.9f} {} {} {} {}\n", t_s, chip_, t.parameter, to_string(t.edge),
                                     value);
        std::cout.flush();
        ++printed;
    }
    void on_error(const GpioError& error) override {
        std::cerr << "hilgate gpio watch: " << error.message << '\n';
    }
    std::uint64_t printed = 0;

  private:
    std::string chip_;
    bool json_;
};

int epoll_timeout_ms(std::optional<Timestamp> deadline, const Clock& clock, std::optional<Timestamp> end) {
    if (end && (!deadline || *end < *deadline)) deadline = end;
    if (!deadline) return -1;
    const auto left = *deadline - clock.now();
    if (left.count() <= 0) return 0;
    return static_cast<int>(std::min<std::int64_t>((left.count() + 999'999) / 1'000'000, 60'000));
}

struct WatchOptions {
    std::string chip;
    std::vector<std::string> lines;
    std::string debounce = "0";
    std::string edge = "both";
    std::uint64_t count = 0;
    double timeout_s = 0;
};

void print_watch_summary(const GpioIo& io, const WatchOptions& w) {
    for (const auto& token : w.lines)
        if (const auto* c = io.input_counters(token))
            std::cerr << fmt::format("{}: {} edges, {} accepted, {} bounces rejected, {} lost edges\n", token,
                                     c->edges, c->samples, c->rejected_bounces, c->missed_edges);
}

int run_watch_loop(GpioIo& io, WatchPrinter& printer, const WatchOptions& w, const Clock& clock) {
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    sigprocmask(SIG_BLOCK, &signals, nullptr);
    const int sfd = ::signalfd(-1, &signals, SFD_CLOEXEC);
    const int ep = ::epoll_create1(EPOLL_CLOEXEC);
    if (sfd < 0 || ep < 0) throw std::runtime_error("epoll/signalfd setup failed");
    epoll_event ev{EPOLLIN, {.u64 = UINT64_MAX}};
    ::epoll_ctl(ep, EPOLL_CTL_ADD, sfd, &ev);
    for (const auto& source : io.event_sources()) {
        epoll_event line_ev{EPOLLIN, {.u64 = source.input}};
        ::epoll_ctl(ep, EPOLL_CTL_ADD, source.fd, &line_ev);
    }
    const auto end = w.timeout_s > 0
                         ? std::optional<Timestamp>(clock.now() +
                                                    std::chrono::nanoseconds(std::llround(w.timeout_s * 1e9)))
                         : std::nullopt;
    std::array<epoll_event, 16> ready{};
    bool stop = false;
    while (!stop && (w.count == 0 || printer.printed < w.count)) {
        const int n =
            ::epoll_wait(ep, ready.data(), ready.size(), epoll_timeout_ms(io.next_deadline(), clock, end));
        for (int i = 0; i < n; ++i) {
            const auto id = ready[static_cast<std::size_t>(i)].data.u64;
            if (id == UINT64_MAX)
                stop = true;
            else
                io.on_readable(static_cast<std::size_t>(id), printer);
        }
        io.on_time(printer);
        if (end && clock.now() >= *end) stop = true;
    }
    ::close(ep);
    ::close(sfd);
    print_watch_summary(io, w);
    return 0;
}

int watch(int argc, char** argv) {
    CLI::App app{"hilgate gpio watch"};
    Common common;
    LineOptions options;
    WatchOptions w;
    app.add_option("CHIP", w.chip, "chip name, label, path or number")->required();
    app.add_option("LINE", w.lines, "line names or offsets")->required();
    app.add_option("--debounce", w.debounce, "debounce window, ms unless a unit is given (5, 5ms, 200us)");
    app.add_option("--edge", w.edge, "edges to print: rising, falling or both");
    app.add_option("--count", w.count, "stop after N printed edges");
    app.add_option("--timeout", w.timeout_s, "stop after S seconds");
    common.add_to(app);
    options.add_to(app);
    if (!parse(app, argc, argv, gpio_manual())) return 0;
    if (!(w.timeout_s >= 0)) throw UsageError("--timeout must be a number of seconds >= 0");
    auto debounce = parse_duration(w.debounce);
    if (!debounce) throw UsageError("--debounce: " + debounce.error());
    auto edge = parse_edge(w.edge);
    if (!edge || *edge == Edge::none) throw UsageError("--edge must be rising, falling or both");
    GpioConfig config;
    config.consumer = "hilgate-gpio-watch";
    for (const auto& token : w.lines)
        config.inputs.push_back(InputConfig{token,
                                            LineRef{w.chip, token},
                                            options.parsed_bias(),
                                            options.active_low,
                                            *debounce,
                                            {TriggerSpec{token, *edge}}});
    auto backend = make_libgpiod_v1_backend(common.dev_dir);
    take(backend->open_chip(w.chip));  // a missing chip reads better without the per-line context
    const MonotonicClock clock;
    auto io = take(GpioIo::open(*backend, clock, config));
    WatchPrinter printer(w.chip, common.json);
    return run_watch_loop(*io, printer, w, clock);
}

}  // namespace

std::string gpio_manual() {
    return R"(hilgate gpio - GPIO discretes (libgpiod): list chips and lines, read, drive and watch lines

SYNOPSIS
  hilgate gpio list [--json] [--dev-dir DIR]
  hilgate gpio get CHIP LINE... [--active-low] [--bias B] [--json] [--dev-dir DIR]
  hilgate gpio set CHIP LINE=VALUE... [--hold S] [--active-low] [--drive D] [--dev-dir DIR]
  hilgate gpio watch CHIP LINE... [--debounce MS] [--edge E] [--count N] [--timeout S] [--active-low]
                     [--bias B] [--json] [--dev-dir DIR]

DESCRIPTION
  CHIP is a chip name (gpiochip0), number (0), path (/dev/gpiochip0) or label (pinctrl-bcm2711).
  LINE is a line name (WOW, as the device tree or gpio-line-names gives it) or an offset (17).

  list    every chip with its label and line count, then one row per line: offset, name, consumer (who
          holds it, or "unused"), direction, active-low and bias.
  get     requests each line as an input, prints LINE=VALUE (0 or 1) and releases it. A line another
          program holds (list shows its consumer, e.g. a running `hilgate run`) is busy and cannot be read.
  set     requests each line as an output driven to VALUE (0, 1, off, on, inactive, active), keeps it for
          --hold seconds (default 0) and releases it. After release the level is up to the GPIO driver (most
          keep it); use --hold, or the bridge's outputs, to guarantee a level for a time.
  watch   requests the lines with both-edge detection and prints each accepted edge with the kernel's
          timestamp (CLOCK_MONOTONIC, seconds): "T CHIP LINE rising|falling VALUE", or JSON
          {"t_s":..,"chip":..,"line":..,"edge":..,"value":..}. With --debounce a new level is accepted only
          after it held for the whole window, and is stamped with the edge that began it. On exit (SIGINT,
          SIGTERM, --count, --timeout) a summary per line goes to stderr: edges, accepted, bounces rejected,
          lost edges (two edges the same way: the kernel dropped the one between).

  Values are logical: with --active-low, 1 means the line is electrically low.
  Access: /dev/gpiochip* must be readable and writable; udev/60-hilgate-gpio.rules gives the gpio group
  that access.

OPTIONS
  --json           one JSON object per line (list: one per chip)
  --active-low     invert: 1 = electrically low
  --bias B         as-is (default), disable, pull-up, pull-down (needs kernel and driver support)
  --drive D        push-pull (default), open-drain, open-source
  --hold S         seconds to keep set lines driven
  --debounce MS    debounce window; a bare number is milliseconds, units ns/us/ms/s are accepted
  --edge E         edges watch prints: both (default), rising, falling
  --count N        watch stops after N printed edges
  --timeout S      watch stops after S seconds
  --dev-dir DIR    where to look for gpiochipN (default /dev)

EXAMPLES
  hilgate gpio list
  hilgate gpio get gpiochip0 WOW 17
  hilgate gpio set gpiochip0 ADC_POWER=0 --hold 5
  hilgate gpio watch pinctrl-bcm2711 WOW --debounce 5 --active-low --json

EXIT STATUS
  0 success; 2 bad arguments or a GPIO error, with one line on stderr: no chips at all ("no GPIO chips
  found (/dev/gpiochip*): ..."), unknown chip or line, permission denied, line busy.
)";
}

int run_gpio(int argc, char** argv) {
    if (argc < 2) throw UsageError("usage: hilgate gpio list|get|set|watch ... (see `hilgate help gpio`)");
    const std::string_view verb = argv[1];
    if (verb == "list") return list(argc - 1, argv + 1);
    if (verb == "get") return get(argc - 1, argv + 1);
    if (verb == "set") return set(argc - 1, argv + 1);
    if (verb == "watch") return watch(argc - 1, argv + 1);
    if (verb == "--help" || verb == "-h") {
        std::cout << gpio_manual();
        return 0;
    }
    throw UsageError("unknown gpio verb '" + std::string(verb) + "' (list, get, set, watch)");
}

}  // namespace hilgate::cli
