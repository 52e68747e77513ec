#pragma once
// Fused substitutes ([[fusion]]): while a parameter is FAILED, the bridge republishes what the other, healthy
// sensors say it is - the baro + radio altimeter blend, the INS + GNSS filter from models/processing - and
// falls back to the reference model only when no fusion can provide it. Pure: fed healthy samples and model
// ticks, asked for a substitute at a time.
#include <array>
#include <cstddef>
#include <optional>
#include <variant>
#include <vector>

#include "bridge/config/fusion_config.hpp"
#include "models/truth/truth_state.hpp"

namespace hilgate::engine {

// A parameter's last two healthy samples; between them and shortly after, linearly interpolated (samples of
// different parameters arrive at different times: a fusion compares them at one time).
class Track {
public:
    void add(double t_s, double value, double quantum);
    bool fresh(double t_s, double max_age_s) const { return n_ > 0 && t_s - t_[1] <= max_age_s; }
    double at(double t_s) const;
    double last_t() const { return t_[1]; }
    double quantum() const { return quantum_; }

private:
    std::array<double, 2> t_{}, v_{};
    int n_ = 0;
    double quantum_ = 0;
};

// The baro altitude's error estimated against radio height + terrain while both are healthy (seed 3.10/3.11).
// Baro FAILED: radio + terrain + the error learnt before. Radio FAILED: baro - error - terrain, at low level.
class AltitudeFusion {
public:
    explicit AltitudeFusion(const config::FusionConfig& c)
        : blender_(c.altitude), max_age_s_(c.max_age_s), max_height_m_(c.altitude.max_radio_height_m) {}
    void observe(std::size_t role, double t_s, double value, double quantum, const models::TruthState& truth);
    void step(double, const models::TruthState&) {}
    std::optional<double> substitute(std::size_t role, double t_s, const models::TruthState& truth) const;
    const models::AltitudeEstimate& estimate() const { return blender_.estimate(); }

private:
    models::AltitudeBlender blender_;
    double max_age_s_, max_height_m_;
    std::array<Track, 2> tracks_;
    double last_update_s_ = -1;
    bool calibrated_ = false;  // the radio has been used at least once
};

// The INS position errors estimated from INS - GNSS (position-only updates) with the Schuler dynamics between
// fixes (seed 3.1/3.9). GNSS FAILED: the corrected INS. INS FAILED: the GNSS position.
class InsGnssFusion {
public:
    explicit InsGnssFusion(const config::FusionConfig& c)
        : filter_(c.ins_gnss), settings_(c.ins_gnss), max_age_s_(c.max_age_s), interval_s_(c.update_interval_s) {}
    void observe(std::size_t role, double t_s, double value, double quantum, const models::TruthState& truth);
    void step(double t_s, const models::TruthState& truth);
    std::optional<double> substitute(std::size_t role, double t_s, const models::TruthState& truth) const;
    const models::InsGnssFilter& filter() const { return filter_; }
    std::uint64_t updates() const { return updates_; }

private:
    void update(double t_s);

    models::InsGnssFilter filter_;
    models::InsGnssFilterSettings settings_;
    double max_age_s_, interval_s_;
    std::array<Track, 4> tracks_;
    double last_step_s_ = -1, last_update_s_ = -1e300;
    std::uint64_t updates_ = 0;
};

class Fusions {
public:
    Fusions(const std::vector<config::FusionConfig>& configs, std::size_t parameters);

    // A healthy sample of a parameter (SI, angles in degrees; the value as republished, bias removed).
    void observe(std::size_t parameter, double t_s, double value, double quantum, const models::TruthState& truth);
    void step(double t_s, const models::TruthState& truth);  // every model tick
    // What the fusion that has this parameter as an input makes of it now; nullopt: none, or not yet known.
    std::optional<double> substitute(std::size_t parameter, double t_s, const models::TruthState& truth) const;
    bool covers(std::size_t parameter) const { return roles_[parameter].fusion != kNone; }

    using Fusion = std::variant<AltitudeFusion, InsGnssFusion>;
    const std::vector<Fusion>& fusions() const { return fusions_; }

private:
    static constexpr std::size_t kNone = ~std::size_t{0};
    struct Role {
        std::size_t fusion = kNone, role = 0;
    };
    std::vector<Fusion> fusions_;
    std::vector<Role> roles_;  // per parameter
};

}  // namespace hilgate::engine
