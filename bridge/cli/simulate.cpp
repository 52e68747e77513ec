// `hilgate simulate CONFIG --duration S [--rate HZ] [--seed N] --out FILE.csv`: the truth source and every
// configured sensor model (with its faults) stepped offline, one CSV row per step.
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "bridge/cli/command.hpp"
#include "bridge/config/model_config.hpp"
#include "bridge/config/toml_reader.hpp"

namespace hilgate::cli {

std::string simulate_manual();

namespace {

struct SimOptions {
    std::string config;
    double duration_s = 0.0;
    double rate_hz = 10.0;
    std::uint64_t seed = 0;
    std::string out;
    bool reference = false;
    bool quiet = false;
    std::vector<std::string> events;  // NAME@T
};

struct FaultSlot {
    models::Fault fault;
    models::Rng rng;
};

struct SimSensor {
    const config::SensorConfig* config;
    std::unique_ptr<models::SensorModel> model;
    double last_step_s = -1.0;
    std::vector<std::vector<FaultSlot>> faults;  // per output
};

struct Event {
    std::string name;
    double t_s;
};

std::vector<Event> parse_events(const std::vector<std::string>& specs) {
    std::vector<Event> out;
    for (const auto& s : specs) {
        const auto at = s.rfind('@');
        double t = 0.0;
        const char* end = s.data() + s.size();
        if (at == std::string::npos || at == 0 || std::from_chars(s.data() + at + 1, end, t).ptr != end)
            throw UsageError("--event takes NAME@SECONDS, not '" + s + "'");
        out.push_back({s.substr(0, at), t});
    }
    return out;
}

std::vector<SimSensor> build_sensors(const config::ModelConfig& cfg, std::uint64_t run_seed) {
    std::vector<SimSensor> sensors;
    for (const auto& s : cfg.sensors) {
        SimSensor sim{&s, config::build_sensor(s, run_seed), -1.0, {}};
        sim.faults.resize(sim.model->outputs().size());
        sensors.push_back(std::move(sim));
    }
    std::uint64_t index = 0;
    for (const auto& f : cfg.faults) {
        ++index;
        if (f.sensor.empty()) {
            std::cerr << "hilgate simulate: " << f.file << ":" << f.line << ": fault target '" << f.target
                      << "' is not a sensor output; it applies in `hilgate run` only\n";
            continue;
        }
        for (auto& s : sensors)
            if (s.config->name == f.sensor) {
                const std::uint64_t seed =
                    models::mix_seed(config::sensor_seed(*s.config, run_seed), 0xFA17 + index);
                s.faults[s.model->output_index(f.output)].push_back(
                    {config::build_fault(f), models::Rng(seed)});
            }
    }
    return sensors;
}

void append_number(std::string& line, double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    line.append(buf, r.ptr);
}

std::string header(const std::vector<SimSensor>& sensors, bool reference) {
    std::string h = "t_s";
    for (const auto& q : models::truth_quantities()) h += ",truth." + std::string(q.name);
    for (const auto& s : sensors)
        for (const auto& o : s.model->outputs()) {
            h += "," + s.config->name + "." + o.name;
            if (reference)
                h += "," + s.config->name + "." + o.name + ".expected," + s.config->name + "." + o.name +
                     ".sigma";
        }
    return h + "\n";
}

// Values for condition triggers: truth.<quantity> and <sensor>.<output> (the realisation before faults).
std::optional<double> lookup(std::string_view name, const models::TruthState& truth,
                             const std::vector<SimSensor>& sensors) {
    if (name.starts_with("truth.")) return models::truth_value(truth, name.substr(6));
    const auto dot = name.find('.');
    if (dot == std::string_view::npos) return std::nullopt;
    for (const auto& s : sensors)
        if (s.config->name == name.substr(0, dot)) {
            const std::size_t i = s.model->output_index(name.substr(dot + 1));
            if (i < s.model->outputs().size() && s.model->available(i)) return s.model->realisation(i);
        }
    return std::nullopt;
}

void step_sensors(std::vector<SimSensor>& sensors, const models::TruthState& truth) {
    for (auto& s : sensors) {
        const double period = s.config->rate_hz > 0.0 ? 1.0 / s.config->rate_hz : 0.0;
        if (s.last_step_s >= 0.0 && truth.t_s - s.last_step_s < period - 1e-9) continue;
        s.model->step(truth, s.last_step_s < 0.0 ? 0.0 : truth.t_s - s.last_step_s);
        s.last_step_s = truth.t_s;
    }
}

void append_outputs(std::string& line, std::vector<SimSensor>& sensors, const models::TruthState& truth,
                    const std::vector<Event>& events, double prev_t, bool reference) {
    const models::ValueLookup values = [&](std::string_view n) { return lookup(n, truth, sensors); };
    for (auto& s : sensors)
        for (std::size_t i = 0; i < s.model->outputs().size(); ++i) {
            std::optional<double> v;
            if (s.model->available(i)) v = s.model->realisation(i);
            for (auto& slot : s.faults[i]) {
                for (const auto& e : events)
                    if (e.t_s > prev_t && e.t_s <= truth.t_s) slot.fault.notify_event(e.name, e.t_s);
                slot.fault.evaluate_trigger(truth.t_s, values);
                if (v) v = slot.fault.apply(truth.t_s, *v, slot.rng);
            }
            line += ',';
            if (v) append_number(line, *v);
            if (reference) {
                const auto r = s.model->reference(i);
                line += ',';
                append_number(line, r.expected);
                line += ',';
                append_number(line, r.sigma);
            }
        }
}

void progress(double done, double total, bool final) {
    const int width = 40;
    const int filled = static_cast<int>(width * done / total);
    std::fprintf(stderr, "\r[%.*s%*s] %3.0f%% %.0f/%.0f s", filled,
                 "########################################", width - filled, "", 100.0 * done / total, done,
                 total);
    if (final) std::fputc('\n', stderr);
}

int run_simulation(const SimOptions& o) {
    const toml::table root = config::load_with_includes(o.config);
    const config::ModelConfig cfg = config::parse_model_config(root, o.config);
    if (cfg.sensors.empty()) throw config::ConfigError(o.config, 1, "no [[sensor]] to simulate");
    auto truth = config::build_truth(cfg.truth);
    auto sensors = build_sensors(cfg, o.seed);
    const auto events = parse_events(o.events);
    std::ofstream out(o.out, std::ios::binary);
    if (!out) throw UsageError("cannot write '" + o.out + "'");
    out << header(sensors, o.reference);
    const auto steps = static_cast<long long>(std::floor(o.duration_s * o.rate_hz + 1e-9));
    const bool tty = !o.quiet && isatty(STDERR_FILENO);
    auto last_draw = std::chrono::steady_clock::now();
    std::string line;
    double prev_t = -1.0;
    for (long long k = 0; k <= steps; ++k) {
        const models::TruthState s = truth->at(static_cast<double>(k) / o.rate_hz);
        step_sensors(sensors, s);
        line.clear();
        append_number(line, s.t_s);
        for (const auto& q : models::truth_quantities()) {
            line += ',';
            append_number(line, q.get(s));
        }
        append_outputs(line, sensors, s, events, prev_t, o.reference);
        line += '\n';
        out << line;
        prev_t = s.t_s;
        if (tty && std::chrono::steady_clock::now() - last_draw > std::chrono::milliseconds(100)) {
            progress(s.t_s, o.duration_s, false);
            last_draw = std::chrono::steady_clock::now();
        }
    }
    if (tty) progress(o.duration_s, o.duration_s, true);
    out.close();
    if (!out) throw UsageError("writing '" + o.out + "' failed");
    return 0;
}

}  // namespace

int run_simulate(int argc, char** argv) {
    CLI::App app("hilgate simulate");
    SimOptions o;
    app.add_option("CONFIG", o.config, "configuration with [truth], [[sensor]], [[fault]]")->required();
    app.add_option("--duration", o.duration_s, "simulated seconds")->required()->check(CLI::PositiveNumber);
    app.add_option("--rate", o.rate_hz, "rows per simulated second (default 10)")->check(CLI::PositiveNumber);
    app.add_option("--seed", o.seed, "run seed mixed into every sensor's seed (default 0)");
    app.add_option("--out", o.out, "CSV file to write")->required();
    app.add_flag("--reference", o.reference, "also write <sensor>.<output>.expected and .sigma columns");
    app.add_option("--event", o.events,
                   "external event NAME@SECONDS for event-triggered faults (repeatable)");
    app.add_flag("--quiet", o.quiet, "no progress bar");
    if (!parse(app, argc, argv, simulate_manual())) return 0;
    return run_simulation(o);
}

std::string simulate_manual() {
    std::string m = R"(NAME
  hilgate simulate - run the truth source and the sensor models offline into a CSV file

SYNOPSIS
  hilgate simulate CONFIG --duration S [--rate HZ] [--seed N] --out FILE.csv [--reference] [--event NAME@T]

DESCRIPTION
  Reads [truth], [[sensor]] and [[fault]] from CONFIG (other sections are ignored), steps the truth and every
  sensor (at its rate_hz, or every row) and writes one row per step: t_s, truth.<quantity>..., then
  <sensor>.<output>... for each sensor in configuration order. SI units, angles in degrees. An output that
  is unavailable (out of range, star below the band, < 4 satellites) or dropped by a fault is an empty cell.
  The same CONFIG and seed give a bit-identical file. A progress bar is drawn when stderr is a terminal.
  Faults on "<sensor>.<output>" apply to the realisation; conditions ("when") may name truth.<quantity> or
  <sensor>.<output>; events come from --event.

OPTIONS
  --duration S      simulated seconds (required)
  --rate HZ         rows per simulated second (default 10)
  --seed N          run seed, mixed with each sensor's seed (or its name) (default 0)
  --out FILE        the CSV file (required)
  --reference       add .expected and .sigma columns (the models' reference)
  --event NAME@T    raise event NAME at T seconds (repeatable)
  --quiet           no progress bar

SENSOR TYPES (parameters: `hilgate help simulate` lists them below)
)";
    for (const auto& t : models::sensor_types()) {
        m += "  " + std::string(t.type) + ": " + std::string(t.summary) + "\n";
        for (const auto& p : t.params) {
            char def[32];
            const auto r = std::to_chars(def, def + sizeof def, p.default_value);
            m += "      " + std::string(p.name) + " = " + std::string(def, r.ptr) + "  " +
                 std::string(p.doc) + "\n";
        }
    }
    m += R"(
EXAMPLES
  hilgate simulate examples/sim-air-data.toml --duration 600 --out air.csv
  hilgate simulate examples/sim-faults.toml --duration 300 --rate 50 --seed 7 --out f.csv --event gear_up@120

EXIT STATUS
  0 written; 2 bad arguments or configuration (file:line: message)
)";
    return m;
}

}  // namespace hilgate::cli
