#include "bridge/stimulus/instrument.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "models/truth/atmosphere.hpp"

namespace hilgate::stimulus {

namespace {

// Commands compare without case, leading ':' and surrounding blanks.
std::string normal(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == ':')) s.remove_prefix(1);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r' || s.back() == '\n')) s.remove_suffix(1);
    std::string out(s);
    for (auto& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return out;
}

// The number in `command` where `templ` has {value} / {rate}; empty when the command is not this template.
std::optional<std::optional<double>> match(const std::string& command, std::string_view templ) {
    if (templ.empty()) return std::nullopt;
    const std::string t = normal(templ);
    auto slot = t.find("{VALUE}");
    if (slot == std::string::npos) slot = t.find("{RATE}");
    if (slot == std::string::npos) return std::nullopt;
    const std::string prefix = t.substr(0, slot);
    const std::string suffix = t.substr(t.find('}', slot) + 1);
    if (!command.starts_with(prefix) || !command.ends_with(suffix) || command.size() < prefix.size() + suffix.size())
        return std::nullopt;
    const auto r = parse_reply(command.substr(prefix.size(), command.size() - prefix.size() - suffix.size()), false);
    if (!r || r->flag) return std::optional<double>{};  // the header matched, the number did not
    return std::optional<double>{r->value};
}

std::string number(double v) {
    char buffer[48];
    std::snprintf(buffer, sizeof buffer, "%.4f", std::abs(v) < 5e-5 ? 0.0 : v);
    return buffer;
}

// A query's reply with the header echoed: "MEAS:PRES? ALT" -> "MEAS:PRES ALT,<value>".
std::string with_header(std::string_view query, const std::string& value) {
    std::string q(query);
    q.erase(std::remove(q.begin(), q.end(), '?'), q.end());
    return q + (q.find(' ') != std::string::npos ? "," : " ") + value;
}

// Where go-to-ground takes a quantity: field pressure, zero speed and rates, the rest zero.
double ground_value(const ProfileQuantity& q) {
    if (q.truth == "static_pressure_pa") return q.to_si.from_si(models::isa::kP0_pa);
    return q.to_si.from_si(0.0);
}

}  // namespace

Instrument::Instrument(Profile profile, InstrumentSettings settings)
    : profile_(std::move(profile)), settings_(settings), rng_(settings.seed) {
    for (const auto& q : profile_.quantities) {
        const double g = std::clamp(ground_value(q), q.min, q.max);
        ground_.push_back(g);
        const double rate_per_s = q.max_rate > 0 ? (q.rate_unit.empty() ? q.max_rate
                                                                          : q.max_rate * q.rate_to_si.scale /
                                                                                q.to_si.scale)
                                                 : std::max(1.0, q.max - q.min);
        quantities_.push_back({g, g, rate_per_s / 4, -1});
    }
}

bool Instrument::fault_active(double t_s) const {
    if (settings_.fault_at_s < 0 || t_s < settings_.fault_at_s) return false;
    return settings_.fault_for_s <= 0 || t_s < settings_.fault_at_s + settings_.fault_for_s;
}

void Instrument::push_error(int code, std::string_view text) {
    if (errors_.size() >= 10) {
        errors_.back() = "-350,\"Queue overflow\"";
        return;
    }
    errors_.push_back(std::to_string(code) + ",\"" + std::string(text) + "\"");
}

void Instrument::go_to_ground() {
    for (std::size_t i = 0; i < quantities_.size(); ++i) quantities_[i].target = ground_[i];
    mode_ = Mode::control;
}

void Instrument::step(double t_s) {
    const double dt = std::max(0.0, t_s - t_s_);
    t_s_ = t_s;
    const bool fault = fault_active(t_s);
    if (mode_ != Mode::control || (fault && settings_.stuck)) return;
    for (std::size_t i = 0; i < quantities_.size(); ++i) {
        auto& q = quantities_[i];
        const double error = q.target - q.actual;
        // Slew-limited far from the target, first order near it: no overshoot.
        const double speed = std::min(q.rate, std::abs(error) / settings_.settle_tau_s);
        q.actual += std::copysign(std::min(std::abs(error), speed * dt), error);
        if (fault && i == 0) q.actual += settings_.leak * dt;
        const double tolerance = profile_.quantities[i].tolerance;
        if (std::abs(q.target - q.actual) <= tolerance) {
            if (q.in_since < 0) q.in_since = t_s;
        } else {
            q.in_since = -1;
        }
    }
}

std::uint32_t Instrument::status_bits(double t_s) const {
    std::uint32_t bits = 0;
    for (std::size_t i = 0; i < quantities_.size(); ++i)
        if (mode_ == Mode::control && quantities_[i].in_since >= 0 && t_s - quantities_[i].in_since >= settings_.dwell_s)
            bits |= profile_.quantities[i].settled_mask;
    return bits;
}

std::optional<std::string> Instrument::handle(std::string_view line, double t_s) {
    step(t_s);
    std::string reply;
    bool any = false;
    while (true) {
        const auto semicolon = line.find(';');
        if (auto r = one(line.substr(0, semicolon), t_s)) {
            reply += (any ? ";" : "") + *r;
            any = true;
        }
        if (semicolon == std::string_view::npos) break;
        line.remove_prefix(semicolon + 1);
    }
    if (!any || (fault_active(t_s) && settings_.no_response)) return std::nullopt;
    return reply;
}

std::optional<std::string> Instrument::one(std::string_view raw, double t_s) {
    const std::string c = normal(raw);
    if (c.empty()) return std::nullopt;
    const auto is = [&c](std::string_view command) { return !command.empty() && c == normal(command); };
    if (c == "*IDN?") return "HILGATE,EMULATED " + profile_.name + ",0,1.0";
    if (c == "*OPC?") return "1";
    if (c == "*RST") {
        mode_ = Mode::measure;
        errors_.clear();
        for (auto& q : quantities_) q.target = q.actual;
        return std::nullopt;
    }
    if (c == "*CLS") {
        errors_.clear();
        return std::nullopt;
    }
    if (is(profile_.error_query) || c == "SYST:ERR?") {
        if (errors_.empty()) return profile_.error_query == "ER" ? "0" : "0,\"No error\"";
        std::string e = errors_.front();
        errors_.pop_front();
        return e;
    }
    if (is(profile_.control)) return mode_ = Mode::control, std::nullopt;
    if (is(profile_.measure)) return mode_ = Mode::measure, std::nullopt;
    if (is(profile_.hold)) return mode_ = Mode::hold, std::nullopt;
    if (std::any_of(profile_.safe.begin(), profile_.safe.end(), is)) {
        if (is(profile_.safe.front())) go_to_ground();
        return std::nullopt;
    }
    if (std::any_of(profile_.init.begin(), profile_.init.end(), is)) return std::nullopt;
    if (is(profile_.safe_query)) {
        bool at_ground = true;
        for (std::size_t i = 0; i < quantities_.size(); ++i)
            at_ground &= std::abs(quantities_[i].actual - ground_[i]) <= profile_.quantities[i].tolerance;
        return at_ground ? profile_.safe_reply : std::string("0");
    }
    if (is(profile_.status_query)) {
        const std::string bits = std::to_string(status_bits(t_s));
        return profile_.echo_header ? with_header(profile_.status_query, bits) : bits;
    }
    for (std::size_t i = 0; i < quantities_.size(); ++i) {
        const auto& pq = profile_.quantities[i];
        auto& q = quantities_[i];
        const auto answer = [&](double v, std::string suffix = {}) {
            const std::string value = number(v) + suffix;
            return profile_.echo_header ? with_header(raw, value) : value;
        };
        if (is(pq.measure)) {
            const double noisy = q.actual + settings_.noise * pq.tolerance * noise_(rng_);
            if (!pq.measure_flag) return answer(noisy);
            const bool in = q.in_since >= 0 && t_s - q.in_since >= settings_.dwell_s && mode_ == Mode::control;
            return answer(noisy, in ? ", 1" : ", 0");
        }
        if (is(pq.set_query)) return answer(q.target);
        if (is(pq.rate_query) && !pq.rate_unit.empty()) return answer(q.rate / pq.rate_to_si.scale * pq.to_si.scale);
        if (auto v = match(c, pq.set)) {
            if (!*v) return push_error(-104, "Data type error"), std::nullopt;
            if (**v < pq.min || **v > pq.max) return push_error(-222, "Data out of range"), std::nullopt;
            if (std::abs(**v - q.target) > pq.tolerance) q.in_since = -1;
            q.target = **v;
            return std::nullopt;
        }
        if (auto v = match(c, pq.rate)) {
            if (!*v) return push_error(-104, "Data type error"), std::nullopt;
            if (**v <= 0 || (pq.max_rate > 0 && **v > pq.max_rate))
                return push_error(-222, "Data out of range"), std::nullopt;
            q.rate = **v * pq.rate_to_si.scale / pq.to_si.scale;
            return std::nullopt;
        }
    }
    push_error(-113, "Undefined header");
    return std::nullopt;
}

}  // namespace hilgate::stimulus
