#include "bridge/config/model_config.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <limits>

#include "bridge/config/config_keys.hpp"
#include "bridge/config/toml_reader.hpp"
#include "models/errors/rng.hpp"
#include "models/truth/csv_truth.hpp"

namespace hilgate::config {
namespace {

using models::FaultType;

struct ProfileKey {
    std::string_view name;
    double models::ProfileSettings::*field;
};
// clang-format off
constexpr ProfileKey kProfileKeys[] = {
    {"start_lat_deg", &models::ProfileSettings::start_lat_deg},
    {"start_lon_deg", &models::ProfileSettings::start_lon_deg},
    {"field_elevation_m", &models::ProfileSettings::field_elevation_m},
    {"start_heading_deg", &models::ProfileSettings::start_heading_deg},
    {"start_utc_s", &models::ProfileSettings::start_utc_s},
    {"wind_from_deg", &models::ProfileSettings::wind_from_deg},
    {"wind_speed_mps", &models::ProfileSettings::wind_speed_mps},
    {"wind_shear_mps_per_km", &models::ProfileSettings::wind_shear_mps_per_km},
    {"qnh_pa", &models::ProfileSettings::qnh_pa},
    {"isa_deviation_k", &models::ProfileSettings::isa_deviation_k},
    {"magnetic_variation_deg", &models::ProfileSettings::magnetic_variation_deg},
    {"terrain_amplitude_m", &models::ProfileSettings::terrain_amplitude_m},
    {"terrain_wavelength_m", &models::ProfileSettings::terrain_wavelength_m},
    {"reference_aoa_deg", &models::ProfileSettings::reference_aoa_deg},
    {"reference_aoa_speed_mps", &models::ProfileSettings::reference_aoa_speed_mps},
    {"other_start_north_m", &models::ProfileSettings::other_start_north_m},
    {"other_start_east_m", &models::ProfileSettings::other_start_east_m},
    {"other_height_m", &models::ProfileSettings::other_height_m},
    {"other_speed_mps", &models::ProfileSettings::other_speed_mps},
    {"other_heading_deg", &models::ProfileSettings::other_heading_deg},
};
// clang-format on

double number(const toml::table& t, std::string_view key, double fallback) {
    return get<double>(t, key).value_or(fallback);
}

models::Segment parse_segment(const toml::table& t) {
    check_table_keys(t, {"truth.segment"});
    models::Segment s;
    const std::string kind = require<std::string>(t, "kind", "a [[truth.segment]]");
    if (!models::parse_segment_kind(kind, s.kind))
        fail_at(*t.get("kind"), "unknown segment kind '" + kind +
                                    "' (taxi, takeoff_roll, climb, level_turn, cruise, descent, approach)");
    s.speed_mps = number(t, "speed_mps", s.speed_mps);
    s.transition_s = number(t, "transition_s", s.transition_s);
    if (t.contains("heading_change_deg") || t.contains("bank_deg")) {
        if (s.kind != models::SegmentKind::level_turn || t.contains("duration_s") ||
            t.contains("turn_rate_degps"))
            fail_at(t,
                    "heading_change_deg/bank_deg define a level_turn instead of duration_s/turn_rate_degps");
        const double bank = require<double>(t, "bank_deg", "a level_turn by heading change");
        if (!(bank > 0.0 && bank < 80.0)) fail_at(*t.get("bank_deg"), "bank_deg must be in (0, 80)");
        s = models::level_turn(require<double>(t, "heading_change_deg", "a level_turn by heading change"),
                               bank, s.speed_mps, s.transition_s);
    } else {
        s.duration_s = require<double>(t, "duration_s", "a [[truth.segment]]");
        s.turn_rate_degps = number(t, "turn_rate_degps", 0.0);
    }
    s.vertical_speed_mps = number(t, "vertical_speed_mps", 0.0);
    if (!(s.duration_s > 0.0)) fail_at(t, "a segment needs duration_s > 0");
    if (s.transition_s < 0.0) fail_at(*t.get("transition_s"), "transition_s must be >= 0");
    return s;
}

TruthConfig parse_truth(const toml::table* t, const std::string& file) {
    TruthConfig truth;
    truth.config_file = file;
    if (!t) return truth;
    truth.line = source_line(*t);
    check_table_keys(*t, {"truth"});
    const std::string source = get<std::string>(*t, "source").value_or("profile");
    if (source == "csv") {
        truth.source = TruthConfig::Source::csv;
        const std::string name = require<std::string>(*t, "file", "[truth] with source = \"csv\"");
        const std::filesystem::path p(name);
        truth.file = p.is_absolute() ? name : (std::filesystem::path(file).parent_path() / p).string();
    } else if (source != "profile") {
        fail_at(*t->get("source"), "[truth] source is \"profile\" or \"csv\", not \"" + source + "\"");
    } else if (t->contains("file")) {
        fail_at(*t->get("file"), "'file' belongs to source = \"csv\"");
    }
    for (const auto& k : kProfileKeys)
        if (auto v = get<double>(*t, k.name)) truth.profile.*(k.field) = *v;
    if (const toml::node* seg = t->get("segment")) {
        const toml::array* list = seg->as_array();
        if (!list || !list->is_array_of_tables()) fail_at(*seg, "segments are [[truth.segment]] tables");
        for (const auto& s : *list) truth.segments.push_back(parse_segment(*s.as_table()));
    }
    return truth;
}

bool snake_case(std::string_view s) {
    if (s.empty() || !std::islower(static_cast<unsigned char>(s[0]))) return false;
    return std::all_of(s.begin(), s.end(), [](char c) {
        return std::islower(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) ||
               c == '_';
    });
}

SensorConfig parse_sensor(const toml::table& t) {
    SensorConfig s;
    s.file = source_file(t);
    s.line = source_line(t);
    s.name = require<std::string>(t, "name", "a [[sensor]]");
    if (!snake_case(s.name)) fail_at(*t.get("name"), "sensor names are snake_case: '" + s.name + "'");
    s.type = require<std::string>(t, "type", "a [[sensor]]");
    const models::SensorTypeInfo* info = models::find_sensor_type(s.type);
    if (!info) {
        std::string known;
        for (const auto& ty : models::sensor_types())
            known += (known.empty() ? "" : ", ") + std::string(ty.type);
        fail_at(*t.get("type"), "unknown sensor type '" + s.type + "' (one of: " + known + ")");
    }
    if (auto seed = get<std::int64_t>(t, "seed")) {
        if (*seed < 0) fail_at(*t.get("seed"), "seed must be >= 0");
        s.seed = static_cast<std::uint64_t>(*seed);
        s.seed_given = true;
    }
    s.rate_hz = number(t, "rate_hz", 0.0);
    if (s.rate_hz < 0.0) fail_at(*t.get("rate_hz"), "rate_hz must be >= 0 (0 = every step)");
    check_table_keys(t, {"sensor", "sensor." + s.type}, config_table("sensor." + s.type).what);
    for (const auto& [key, node] : t) {
        const std::string_view k = key.str();
        if (k == "name" || k == "type" || k == "seed" || k == "rate_hz") continue;
        std::optional<double> v;
        if (auto i = node.value_exact<std::int64_t>())
            v = static_cast<double>(*i);
        else if (auto d = node.value_exact<double>())
            v = *d;
        else if (auto b = node.value_exact<bool>())
            v = *b ? 1.0 : 0.0;
        if (!v) fail_at(node, "'" + std::string(k) + "' is a number");
        s.params.emplace(std::string(k), *v);
    }
    try {
        (void)models::resolve_params(*info, s.params);
    } catch (const std::invalid_argument& e) {
        fail_at(t, e.what());
    }
    return s;
}

bool parse_condition(std::string_view text, models::Trigger& trigger) {
    static constexpr std::string_view ops[] = {"<=", ">=", "==", "!=", "<", ">"};
    for (auto op : ops) {
        const auto pos = text.find(op);
        if (pos == std::string_view::npos) continue;
        auto trim = [](std::string_view s) {
            while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
            while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
            return s;
        };
        const std::string name(trim(text.substr(0, pos)));
        const std::string value(trim(text.substr(pos + op.size())));
        if (name.empty() || value.empty()) return false;
        std::size_t used = 0;
        try {
            trigger.threshold = std::stod(value, &used);
        } catch (const std::exception&) {
            return false;
        }
        if (used != value.size()) return false;
        trigger.kind = models::Trigger::Kind::condition;
        trigger.value_name = name;
        models::parse_compare(op, trigger.compare);
        return true;
    }
    return false;
}

void parse_schedule(const toml::table& t, models::Schedule& s, models::Trigger& trigger) {
    s.start_s = number(t, "start_s", 0.0);
    s.end_s = number(t, "end_s", std::numeric_limits<double>::infinity());
    s.ramp_s = number(t, "ramp_s", 0.0);
    s.repeat_s = number(t, "repeat_s", 0.0);
    if (s.start_s < 0.0) fail_at(*t.get("start_s"), "start_s must be >= 0");
    if (!(s.end_s > s.start_s)) fail_at(*t.get("end_s"), "end_s must be after start_s");
    if (s.ramp_s < 0.0) fail_at(*t.get("ramp_s"), "ramp_s must be >= 0");
    if (s.repeat_s < 0.0 || (s.repeat_s > 0.0 && !(s.end_s - s.start_s < s.repeat_s)))
        fail_at(*t.get("repeat_s"), "repeat_s must be longer than the window end_s - start_s");
    if (t.contains("when") && t.contains("event")) fail_at(t, "a fault has one trigger: 'when' or 'event'");
    if (auto when = get<std::string>(t, "when")) {
        if (!parse_condition(*when, trigger))
            fail_at(*t.get("when"),
                    "a condition reads \"name < number\" (<, <=, >, >=, ==, !=): '" + *when + "'");
    } else if (auto event = get<std::string>(t, "event")) {
        trigger.kind = models::Trigger::Kind::event;
        trigger.event = *event;
    }
}

// The keys of a fault of this type: every fault's (schedule, trigger) and its type's own
// (bridge/config/config_keys.cpp).
void check_fault_keys(const toml::table& t, const std::string& type) {
    check_table_keys(t, {"fault", "fault." + type}, config_table("fault." + type).what);
}

models::FaultSpec parse_value_fault(const toml::table& t, FaultType type, const std::string& type_name) {
    check_fault_keys(t, type_name);
    models::FaultSpec f;
    f.type = type;
    const std::string what = "a '" + type_name + "' fault";
    if (auto v = get<double>(t, "value")) {
        f.value = *v;
        f.has_value = true;
    } else if (type == FaultType::bias || type == FaultType::scale || type == FaultType::noise ||
               type == FaultType::quantise || type == FaultType::oscillation) {
        fail_at(t, what + " needs 'value'");
    }
    if (type == FaultType::drift) f.rate_per_s = require<double>(t, "rate_per_s", what);
    if (type == FaultType::delay) {
        f.delay_s = require<double>(t, "delay_s", what);
        if (!(f.delay_s > 0.0)) fail_at(*t.get("delay_s"), "delay_s must be > 0");
    }
    if (type == FaultType::noise && f.value < 0.0) fail_at(*t.get("value"), "a noise sigma is >= 0");
    if (type == FaultType::spike) {
        f.probability = number(t, "probability", 0.0);
        if (f.probability < 0.0 || f.probability > 1.0)
            fail_at(*t.get("probability"), "probability is in [0, 1]");
        if (const toml::node* times = t.get("times_s")) {
            const toml::array* list = times->as_array();
            if (!list) fail_at(*times, "times_s = [t1, t2, ...]");
            for (const auto& e : *list) {
                auto v = e.value<double>();
                if (!v) fail_at(e, "times_s holds numbers");
                f.times_s.push_back(*v);
            }
            std::sort(f.times_s.begin(), f.times_s.end());
        }
        if (f.probability == 0.0 && f.times_s.empty()) fail_at(t, what + " needs 'probability' or 'times_s'");
        if (!f.has_value) fail_at(t, what + " needs 'value' (the spike amplitude)");
    }
    if (type == FaultType::intermittent) {
        f.on_s = require<double>(t, "on_s", what);
        f.off_s = require<double>(t, "off_s", what);
        if (!(f.on_s > 0.0 && f.off_s > 0.0)) fail_at(t, "on_s and off_s must be > 0");
    }
    if (type == FaultType::oscillation) {
        f.frequency_hz = require<double>(t, "frequency_hz", what);
        f.phase_deg = number(t, "phase_deg", 0.0);
    }
    parse_schedule(t, f.schedule, f.trigger);
    return f;
}

models::BusFaultKind parse_bus_kind(const toml::table& t, const std::string& type) {
    const std::string what = "a '" + type + "' fault";
    auto probability = [&] {
        const double p = number(t, "probability", 1.0);
        if (p < 0.0 || p > 1.0) fail_at(*t.get("probability"), "probability is in [0, 1]");
        return p;
    };
    if (type == "ssm") {
        check_fault_keys(t, type);
        const auto ssm = require<std::int64_t>(t, "ssm", what);
        if (ssm < 0 || ssm > 3) fail_at(*t.get("ssm"), "ssm is a 2-bit code 0..3");
        return models::SsmForcing{static_cast<std::uint8_t>(ssm)};
    }
    if (type == "parity") {
        check_fault_keys(t, type);
        return models::ParityCorruption{probability()};
    }
    if (type == "rate") {
        check_fault_keys(t, type);
        const double f = require<double>(t, "factor", what);
        if (!(f > 0.0)) fail_at(*t.get("factor"), "factor must be > 0");
        return models::RateChange{f};
    }
    if (type == "frame_drop") {
        check_fault_keys(t, type);
        return models::FrameDrop{probability()};
    }
    if (type == "frame_delay") {
        check_fault_keys(t, type);
        return models::FrameDelay{require<double>(t, "delay_s", what)};
    }
    check_fault_keys(t, type);
    const auto code = require<std::int64_t>(t, "code", what);
    if (code < 1 || code > 255) fail_at(*t.get("code"), "a Modbus exception code is 1..255");
    return models::ModbusException{static_cast<std::uint8_t>(code)};
}

void parse_fault(const toml::table& t, ModelConfig& out) {
    const std::string target = require<std::string>(t, "target", "a [[fault]]");
    const std::string type = require<std::string>(t, "type", "a [[fault]]");
    FaultType value_type{};
    if (models::parse_fault_type(type, value_type)) {
        FaultConfig f;
        f.file = source_file(t);
        f.line = source_line(t);
        f.target = target;
        f.spec = parse_value_fault(t, value_type, type);
        const auto dot = target.find('.');
        if (dot != std::string::npos) {
            if (const SensorConfig* s = out.find_sensor(target.substr(0, dot))) {
                f.sensor = s->name;
                f.output = target.substr(dot + 1);
                const auto model = models::make_sensor(s->type, s->params, 0);
                if (model->output_index(f.output) == model->outputs().size()) {
                    std::string list;
                    for (const auto& o : model->outputs()) list += (list.empty() ? "" : ", ") + o.name;
                    fail_at(*t.get("target"),
                            "sensor '" + s->name + "' has no output '" + f.output + "' (" + list + ")");
                }
            }
        }
        out.faults.push_back(std::move(f));
        return;
    }
    static constexpr std::string_view bus_types[] = {"ssm",        "parity",      "rate",
                                                     "frame_drop", "frame_delay", "modbus_exception"};
    if (std::find(std::begin(bus_types), std::end(bus_types), type) == std::end(bus_types))
        fail_at(*t.get("type"),
                "unknown fault type '" + type +
                    "' (bias, drift, scale, noise, stuck, dropout, delay, spike, quantise, intermittent, "
                    "oscillation; bus: ssm, parity, rate, frame_drop, frame_delay, modbus_exception)");
    BusFaultConfig b;
    b.file = source_file(t);
    b.line = source_line(t);
    b.fault.target = target;
    b.fault.kind = parse_bus_kind(t, type);
    models::Schedule schedule;
    models::Trigger trigger;
    parse_schedule(t, schedule, trigger);
    b.fault.activation = models::Activation(schedule, trigger);
    out.bus_faults.push_back(std::move(b));
}

const toml::array* array_of_tables(const toml::table& root, std::string_view key) {
    const toml::node* node = root.get(key);
    if (!node) return nullptr;
    const toml::array* a = node->as_array();
    if (!a || !a->is_array_of_tables())
        fail_at(*node, "'" + std::string(key) + "' entries are [[" + std::string(key) + "]] tables");
    return a;
}

}  // namespace

const SensorConfig* ModelConfig::find_sensor(std::string_view name) const {
    for (const auto& s : sensors)
        if (s.name == name) return &s;
    return nullptr;
}

ModelConfig parse_model_config(const toml::table& root, const std::string& file) {
    ModelConfig out;
    const toml::node* truth = root.get("truth");
    if (truth && !truth->is_table()) fail_at(*truth, "[truth] is a table");
    out.truth = parse_truth(truth ? truth->as_table() : nullptr, file);
    if (const toml::array* sensors = array_of_tables(root, "sensor"))
        for (const auto& node : *sensors) {
            SensorConfig s = parse_sensor(*node.as_table());
            if (const SensorConfig* other = out.find_sensor(s.name))
                fail_at(node, "sensor '" + s.name + "' is already defined at " + other->file + ":" +
                                  std::to_string(other->line));
            out.sensors.push_back(std::move(s));
        }
    if (const toml::array* faults = array_of_tables(root, "fault"))
        for (const auto& node : *faults) parse_fault(*node.as_table(), out);
    return out;
}

std::uint64_t sensor_seed(const SensorConfig& sensor, std::uint64_t run_seed) {
    const std::uint64_t own =
        sensor.seed_given ? sensor.seed : models::name_seed(sensor.name.data(), sensor.name.size());
    return models::mix_seed(own, run_seed);
}

std::unique_ptr<models::TruthSource> build_truth(const TruthConfig& truth) {
    if (truth.source == TruthConfig::Source::csv) {
        try {
            return std::make_unique<models::CsvTruth>(
                models::CsvTruth::from_file(truth.file, {truth.profile.qnh_pa, truth.profile.isa_deviation_k},
                                            truth.profile.start_utc_s));
        } catch (const std::runtime_error& e) {
            throw ConfigError(truth.config_file, truth.line, std::string("[truth] ") + e.what());
        }
    }
    return std::make_unique<models::FlightProfile>(
        truth.profile, truth.segments.empty() ? models::FlightProfile::demo_segments() : truth.segments);
}

std::unique_ptr<models::SensorModel> build_sensor(const SensorConfig& sensor, std::uint64_t run_seed) {
    try {
        return models::make_sensor(sensor.type, sensor.params, sensor_seed(sensor, run_seed));
    } catch (const std::invalid_argument& e) {
        throw ConfigError(sensor.file, sensor.line, e.what());
    }
}

models::Fault build_fault(const FaultConfig& fault) {
    return models::Fault(fault.spec);
}

}  // namespace hilgate::config
