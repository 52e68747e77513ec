// CAN bindings from the configuration: CANaerospace ids, DBC signals, units, the DBC file, bound tables.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "bridge/config/toml_reader.hpp"
#include "bridge/engine/can_port.hpp"
#include "drivers/can/dbc.hpp"

namespace hilgate::engine {

using config::ConfigError;

// Relative to the file the bus is written in (the copied key keeps no source position: errors are at the
// bus).
void CanPort::load_dbc(const std::string& name) {
    const auto& bus = config();
    const std::filesystem::path path(name);
    const auto base = std::filesystem::path(bus.file).parent_path();
    dbc_path_ = path.is_absolute() || base.empty() ? name : (base / path).string();
    auto map = can::read_dbc(dbc_path_);
    if (!map && map.error().line == 0)
        throw ConfigError(bus.file, bus.line, "dbc '" + dbc_path_ + "': " + map.error().message);
    if (!map) throw ConfigError(dbc_path_, static_cast<int>(map.error().line), map.error().message);
    dbc_ = std::move(*map);
}

namespace {

std::optional<canas::DataType> parse_type(std::string_view text) {
    for (std::uint8_t t = 0; t < 32; ++t) {
        const auto layout = canas::layout_of(t);
        if (!layout || layout->count != 1) continue;
        if (layout->kind != canas::TypeLayout::Kind::real &&
            layout->kind != canas::TypeLayout::Kind::signed_int &&
            layout->kind != canas::TypeLayout::Kind::unsigned_int)
            continue;
        if (layout->name == text) return static_cast<canas::DataType>(t);
    }
    return std::nullopt;
}

CanBinding canas_binding(const config::Binding& b, std::string_view what) {
    const canas::Parameter* standard = nullptr;
    std::int64_t id = -1;
    if (auto name = config::get<std::string>(b.spec, "name")) {
        for (const auto& row : canas::standard_parameters())
            if (row.name == *name) standard = &row;
        if (!standard)
            throw ConfigError(b.file, b.line,
                              "'" + *name + "' is not a CANaerospace standard parameter name");
        id = standard->id;
    }
    if (auto explicit_id = config::get<std::int64_t>(b.spec, "id")) {
        if (standard && *explicit_id != id)
            throw ConfigError(b.file, b.line, "id and name name different parameters");
        id = *explicit_id;
        standard = canas::find_parameter(static_cast<std::uint16_t>(id & 0x7FF));
    }
    if (id < 0 || id > 2047)
        throw ConfigError(
            b.file, b.line,
            std::string(what) + " needs id = 0..2047 (11-bit) or name, or a DBC message and signal");
    const auto type_text = config::get<std::string>(b.spec, "type").value_or("FLOAT");
    const auto type = parse_type(type_text);
    if (!type)
        throw ConfigError(b.file, b.line,
                          "type '" + type_text +
                              "' is not a one-element numeric CANaerospace type (FLOAT, LONG, SHORT, ...)");
    std::string unit_text =
        config::get<std::string>(b.spec, "unit").value_or(standard ? std::string(standard->unit) : "");
    const auto unit = units::to_si(unit_text);
    if (!unit) throw ConfigError(b.file, b.line, "unit '" + unit_text + "' has no SI conversion");
    return {static_cast<std::uint16_t>(id), *type, *unit, std::nullopt};
}

// By name, or by id (an 11-bit and a 29-bit message of one number: by name only).
const can::MessageDef& find_message(const config::Binding& b, const can::SignalMap& dbc) {
    const toml::node* node = b.spec.get("message");
    const can::MessageDef* m = nullptr;
    if (auto name = node->value_exact<std::string>()) {
        m = dbc.find(*name);
        if (!m) throw ConfigError(b.file, b.line, "the DBC has no message '" + *name + "'");
    } else if (auto id = node->value_exact<std::int64_t>(); id && *id >= 0 && *id <= can::kExtendedIdMask) {
        const auto* standard = dbc.find(static_cast<std::uint32_t>(*id), false);
        const auto* extended = dbc.find(static_cast<std::uint32_t>(*id), true);
        if (standard && extended)
            throw ConfigError(b.file, b.line, "two DBC messages have id " + std::to_string(*id));
        m = standard ? standard : extended;
        if (!m) throw ConfigError(b.file, b.line, "the DBC has no message with id " + std::to_string(*id));
    } else {
        throw ConfigError(b.file, b.line, "message is a DBC message name or id");
    }
    if (m->length > can::kClassicMaxLen)
        throw ConfigError(b.file, b.line, "message '" + m->name + "' is CAN FD: not supported");
    return *m;
}

// A frame of the message with every signal zero: the image its bound signals are written into.
can::CanFrame empty_frame(const can::MessageDef& def) {
    can::CanFrame f;
    f.id = def.id;
    f.extended = def.extended;
    f.len = def.length;
    return f;
}

CanBinding dbc_binding(const config::Binding& b, const can::SignalMap* dbc) {
    if (!dbc)
        throw ConfigError(b.file, b.line, "message and signal need a DBC: dbc = \"file.dbc\" on the bus");
    if (!b.spec.contains("message") || !b.spec.contains("signal"))
        throw ConfigError(b.file, b.line, "a DBC binding needs both message and signal");
    const auto& message = find_message(b, *dbc);
    const auto name = config::get<std::string>(b.spec, "signal").value();
    const can::Signal* s = message.signal(name);
    if (!s) throw ConfigError(b.file, b.line, "message '" + message.name + "' has no signal '" + name + "'");
    const std::string unit_text = config::get<std::string>(b.spec, "unit").value_or(s->unit);
    const auto unit = units::to_si(unit_text);
    if (!unit)
        throw ConfigError(
            b.file, b.line,
            "signal '" + name + "': unit '" + unit_text + "' has no SI conversion (say unit = \"...\")");
    const DbcSignalRef ref{static_cast<std::uint16_t>(&message - dbc->messages.data()),
                           static_cast<std::uint16_t>(s - message.signals.data()),
                           std::abs(s->scale) * unit->scale};
    return {0, canas::DataType::float_, *unit, ref};
}

}  // namespace

CanBinding read_can_binding(const config::Binding& b, const config::ParameterConfig& p, bool input,
                            const can::SignalMap* dbc) {
    const std::string_view what = input ? "a source binding on a can bus" : "a publish binding on a can bus";
    if (input)
        config::check_table_keys(b.spec, {"binding.can.source"}, what);
    else
        config::check_table_keys(b.spec, {"binding.can.publish"}, what);
    const bool dbc_style = b.spec.contains("message") || b.spec.contains("signal");
    if (dbc_style && (b.spec.contains("id") || b.spec.contains("name") || b.spec.contains("type")))
        throw ConfigError(
            b.file, b.line,
            "a can binding is CANaerospace (id / name, type) or a DBC signal (message, signal), not both");
    CanBinding binding = dbc_style ? dbc_binding(b, dbc) : canas_binding(b, what);
    const auto si =
        p.unit.empty() ? std::nullopt : units::to_si(p.unit == "1" ? "" : p.unit);  // "1": dimensionless
    if (si && si->si_unit != binding.unit.si_unit)
        throw ConfigError(b.file, b.line,
                          "the bus unit converts to '" + std::string(binding.unit.si_unit) +
                              "', parameter '" + p.name + "' is in '" + p.unit + "'");
    return binding;
}

const CanBinding* CanPort::input_binding(std::size_t parameter) const {
    if (parameter >= input_by_parameter_.size() || !input_by_parameter_[parameter]) return nullptr;
    return &inputs_[*input_by_parameter_[parameter]];
}

Intervals CanPort::bind_input(std::size_t parameter, const config::ParameterConfig& p,
                              const config::Binding& b) {
    Bound bound{read_can_binding(b, p, true, dbc_ ? &*dbc_ : nullptr), parameter};
    // CANaerospace and most DBC files define no rates: the stream's expected interval is the binding's (0:
    // not checked).
    const double min_s = config::get<double>(b.spec, "min_interval_ms").value_or(0) * 1e-3;
    const double max_s = config::get<double>(b.spec, "max_interval_ms").value_or(0) * 1e-3;
    if (min_s < 0 || max_s < 0 || (max_s > 0 && min_s > max_s))
        throw ConfigError(b.file, b.line, "min_interval_ms <= max_interval_ms, both >= 0");
    if (bound.dbc) {
        bind_dbc_input(bound, b);
    } else {
        if (input_of_id_[bound.id] != 0)
            throw ConfigError(b.file, b.line,
                              "CAN id " + std::to_string(bound.id) + " is bound twice on this bus");
        inputs_.push_back(bound);
        input_of_id_[bound.id] = static_cast<std::int32_t>(inputs_.size());
    }
    if (input_by_parameter_.size() <= parameter) input_by_parameter_.resize(parameter + 1);
    input_by_parameter_[parameter] = inputs_.size() - 1;
    return {min_s, max_s};
}

void CanPort::bind_dbc_input(Bound bound, const config::Binding& b) {
    const can::MessageDef& def = dbc_->messages[bound.dbc->message];
    auto in = std::find_if(dbc_in_.begin(), dbc_in_.end(), [&](const DbcIn& d) { return d.def == &def; });
    if (in == dbc_in_.end()) {
        if (!def.extended && input_of_id_[def.id] != 0)
            throw ConfigError(b.file, b.line,
                              "CAN id " + std::to_string(def.id) + " is bound twice on this bus");
        dbc_in_.push_back(
            {&def, {}, std::vector<can::SignalValue>(def.signals.size()), std::nullopt, empty_frame(def), 0});
        in = dbc_in_.end() - 1;
        if (!def.extended) input_of_id_[def.id] = -static_cast<std::int32_t>(dbc_in_.size());
    }
    for (std::size_t i : in->bound)
        if (inputs_[i].dbc->signal == bound.dbc->signal)
            throw ConfigError(
                b.file, b.line,
                "signal '" + def.signals[bound.dbc->signal].name + "' is bound twice on this bus");
    bound.message = static_cast<std::size_t>(in - dbc_in_.begin());
    inputs_.push_back(bound);
    in->bound.push_back(inputs_.size() - 1);
    if (!in->lead && def.signals[bound.dbc->signal].mux != can::MuxRole::multiplexed)
        in->lead = inputs_.size() - 1;
}

std::size_t CanPort::dbc_output(std::uint16_t message) {
    const can::MessageDef& def = dbc_->messages[message];
    for (std::size_t i = 0; i < dbc_out_.size(); ++i)
        if (dbc_out_[i].def == &def) return i;
    dbc_out_.push_back({&def, empty_frame(def)});
    return dbc_out_.size() - 1;
}

void CanPort::bind_output(std::size_t parameter, const config::ParameterConfig& p, const config::Binding& b) {
    if (outputs_by_parameter_.size() <= parameter) outputs_by_parameter_.resize(parameter + 1);
    Bound bound{read_can_binding(b, p, false, dbc_ ? &*dbc_ : nullptr), parameter};
    if (bound.dbc) bound.message = dbc_output(bound.dbc->message);
    outputs_by_parameter_[parameter].push_back(bound);
}

}  // namespace hilgate::engine
