// Fused substitutes: the baro + radio blend and the INS + GNSS filter stand in for a failed sensor with what
// the healthy ones say; expected values come from the synthetic flights below, not from the code.
#include <cmath>
#include <doctest/doctest.h>
#include <toml++/toml.h>

#include "bridge/config/bridge_config.hpp"
#include "bridge/config/config_error.hpp"
#include "bridge/engine/channel.hpp"
#include "bridge/engine/fusion.hpp"
#include "models/truth/wgs84.hpp"

using namespace hilgate;
using engine::AltitudeFusion;
using engine::InsGnssFusion;

namespace {
constexpr double kMetresPerDegLat = 111'250.0;  // near 50 deg N (meridian radius 6.374e6 m)
}

TEST_CASE("fusion track: linear between the last two samples, extrapolated one interval at most") {
    engine::Track t;
    t.add(0.0, 0.0, 0.0);
    CHECK(t.at(5.0) == 0.0);  // one sample: its value
    t.add(1.0, 10.0, 0.5);
    CHECK(t.at(0.5) == doctest::Approx(5.0));
    CHECK(t.at(1.5) == doctest::Approx(15.0));
    CHECK(t.at(9.0) == doctest::Approx(20.0));
    CHECK(t.fresh(2.9, 2.0));
    CHECK_FALSE(t.fresh(3.1, 2.0));
    CHECK(t.quantum() == 0.5);
}

TEST_CASE("altitude fusion: the baro error learnt against radio + terrain stands in for either sensor") {
    config::FusionConfig c;
    c.kind = config::FusionKind::altitude;
    c.max_age_s = 0.5;
    AltitudeFusion f(c);
    models::TruthState truth;
    truth.terrain_height_m = 200.0;
    const double baro_error_m = 30.0;
    const auto altitude = [](double t) { return 300.0 + 2.0 * t; };  // climbing through low level
    CHECK_FALSE(f.substitute(config::kBaro, 0.0, truth));            // nothing learnt yet
    double t = 0;
    for (int i = 0; i < 600; ++i, t = i * 0.1) {
        f.observe(config::kRadio, t, altitude(t) - truth.terrain_height_m, 0.0, truth);
        f.observe(config::kBaro, t, altitude(t) + baro_error_m, 0.0, truth);
    }
    t = 59.9;
    CHECK(f.estimate().baro_error_m == doctest::Approx(baro_error_m).epsilon(0.01));
    // Baro failed (no longer fed): radio + terrain + the learnt error.
    for (int i = 0; i < 20; ++i) {
        t += 0.1;
        f.observe(config::kRadio, t, altitude(t) - truth.terrain_height_m, 0.0, truth);
    }
    REQUIRE(f.substitute(config::kBaro, t, truth));
    CHECK(*f.substitute(config::kBaro, t, truth) == doctest::Approx(altitude(t) + baro_error_m).epsilon(1e-3));
    // Radio failed: baro - error - terrain, while the baro is fresh.
    const double t_radio_gone = t;
    for (int i = 0; i < 20; ++i) {
        t += 0.1;
        f.observe(config::kBaro, t, altitude(t) + baro_error_m, 0.0, truth);
    }
    REQUIRE(f.substitute(config::kRadio, t, truth));
    CHECK(*f.substitute(config::kRadio, t, truth) ==
          doctest::Approx(altitude(t) - truth.terrain_height_m).epsilon(1e-3));
    CHECK_FALSE(f.substitute(config::kBaro, t, truth));  // its radio is stale now
    CHECK(t - t_radio_gone > c.max_age_s);
    // Above the blend's height the radio substitute is not offered.
    f.observe(config::kBaro, t + 0.1, 2000.0, 0.0, truth);
    CHECK_FALSE(f.substitute(config::kRadio, t + 0.1, truth));
}

namespace {
// A flight due north at 100 m/s from 50 N 30 E; the INS reads north of the truth by 300 m + 0.5 m/s x t.
struct NorthFlight {
    double lat0_deg = 50.0;
    double lat_deg(double t) const { return lat0_deg + 100.0 * t / kMetresPerDegLat; }
    static double ins_error_m(double t) { return 300.0 + 0.5 * t; }
    models::TruthState truth(double t) const {
        models::TruthState s;
        s.t_s = t;
        s.lat_rad = lat_deg(t) * models::wgs84::kDeg;
        s.lon_rad = 30.0 * models::wgs84::kDeg;
        s.height_m = 3000.0;
        return s;
    }
};
}  // namespace

TEST_CASE("ins+gnss fusion: through a GNSS dropout the corrected INS stands in for the GNSS position") {
    config::FusionConfig c;
    c.kind = config::FusionKind::ins_gnss;
    c.ins_gnss.initial_position_sigma_m = 500.0;
    InsGnssFusion f(c);
    const NorthFlight flight;
    const auto feed = [&](double t, bool gnss) {
        const auto s = flight.truth(t);
        f.step(t, s);
        if (std::lround(t * 100) % 10 == 0) {  // INS words at 10 Hz
            f.observe(config::kInsLatitude, t, flight.lat_deg(t) + NorthFlight::ins_error_m(t) / kMetresPerDegLat, 0, s);
            f.observe(config::kInsLongitude, t, 30.0, 0, s);
        }
        if (gnss && std::lround(t * 100) % 20 == 5) {  // GNSS at 5 Hz, between the INS words
            f.observe(config::kGnssLatitude, t, flight.lat_deg(t), 0, s);
            f.observe(config::kGnssLongitude, t, 30.0, 0, s);
        }
    };
    double t = 0;
    feed(t, true);
    CHECK_FALSE(f.substitute(config::kGnssLatitude, t, flight.truth(t)));  // no fix yet
    for (int i = 1; i <= 12000; ++i) feed(t = i * 0.01, true);            // 120 s, one update per second
    CHECK(f.updates() >= 100);
    const auto e = f.filter().estimate();
    CHECK(e.north_m == doctest::Approx(NorthFlight::ins_error_m(t)).epsilon(0.03));
    for (int i = 12001; i <= 14000; ++i) feed(t = i * 0.01, false);  // 20 s without GNSS
    const auto sub = f.substitute(config::kGnssLatitude, t, flight.truth(t));
    REQUIRE(sub);
    const double error_m = (*sub - flight.lat_deg(t)) * kMetresPerDegLat;
    const double raw_ins_error_m = NorthFlight::ins_error_m(t);
    CHECK(std::abs(error_m) < 15.0);  // the raw INS is 370 m off
    CHECK(raw_ins_error_m > 360.0);
    REQUIRE(f.substitute(config::kGnssLongitude, t, flight.truth(t)));
    CHECK(*f.substitute(config::kGnssLongitude, t, flight.truth(t)) == doctest::Approx(30.0).epsilon(1e-7));
    CHECK_FALSE(f.substitute(config::kInsLatitude, t, flight.truth(t)));  // the GNSS is stale: nothing for the INS
}

TEST_CASE("fusions: route each parameter to its fusion and role; others get none") {
    config::FusionConfig alt;
    alt.kind = config::FusionKind::altitude;
    alt.inputs = {3, 1};  // baro = parameter 3, radio = parameter 1
    engine::Fusions fusions({alt}, 5);
    CHECK(fusions.covers(3));
    CHECK(fusions.covers(1));
    CHECK_FALSE(fusions.covers(0));
    models::TruthState truth;
    truth.terrain_height_m = 100;
    fusions.observe(1, 0.0, 400.0, 0, truth);  // radio
    fusions.observe(3, 0.0, 520.0, 0, truth);  // baro: learns an error of 20 m
    fusions.observe(0, 0.0, 1e9, 0, truth);    // not an input: ignored
    REQUIRE(fusions.substitute(3, 0.0, truth));
    CHECK(*fusions.substitute(3, 0.0, truth) == doctest::Approx(520.0));
    CHECK(*fusions.substitute(1, 0.0, truth) == doctest::Approx(400.0));
    CHECK_FALSE(fusions.substitute(0, 0.0, truth));
}

TEST_CASE("channel: FAILED prefers the fused substitute and says so; the reference otherwise") {
    config::ParameterConfig p;
    p.on_failed = config::OnFailed::substitute;
    engine::Channel c(p, 0, 0, 0);
    std::vector<engine::HealthEvent> events;
    engine::Measurement m;
    m.status_valid = false;
    m.failure_declared = true;
    engine::ReferenceValue ref{100.0, 1.0, true, 97.0};
    auto d = c.on_measurement(m, ref, events, 0);
    CHECK(d.substituted);
    CHECK(d.fused);
    CHECK(d.value == 97.0);
    ref.fused.reset();
    m.t_s = 1;
    d = c.on_measurement(m, ref, events, 0);
    CHECK(d.substituted);
    CHECK_FALSE(d.fused);
    CHECK(d.value == 100.0);
    CHECK(c.substituted() == 2);
    CHECK(c.fused() == 1);
}

namespace {
std::string config_error(const std::string& text) {
    try {
        config::parse_bridge_config(toml::parse(text, std::string_view("f.toml")), "f.toml");
    } catch (const config::ConfigError& e) {
        return e.what();
    }
    return "";
}
const char* kParameters = R"(
[[parameter]]
name = "baro"
model = "b.altitude_m"
[[parameter]]
name = "ra"
model = "r.height_m"
)";
}  // namespace

TEST_CASE("fusion config: inputs by parameter name, each in one fusion; errors at their line") {
    const std::string good = std::string(kParameters) + "[[fusion]]\ntype = \"altitude\"\nbaro = \"baro\"\nradio = \"ra\"\n";
    const auto c = config::parse_bridge_config(toml::parse(good, std::string_view("f.toml")), "f.toml");
    REQUIRE(c.fusions.size() == 1);
    CHECK(c.fusions[0].inputs == std::vector<std::size_t>{0, 1});
    CHECK(config_error(std::string(kParameters) + "[[fusion]]\ntype = \"altitude\"\nbaro = \"baro\"\nradio = \"rb\"\n") ==
          "f.toml:11: no [[parameter]] named 'rb'");
    CHECK(config_error(std::string(kParameters) + "[[fusion]]\ntype = \"altitude\"\nbaro = \"ra\"\nradio = \"ra\"\n") ==
          "f.toml:8: parameter 'ra' has two roles in this fusion");
    CHECK(config_error(good + "[[fusion]]\ntype = \"altitude\"\nbaro = \"baro\"\nradio = \"ra\"\n").find(
              "parameter 'baro' is already in the fusion at f.toml:8") != std::string::npos);
    CHECK(config_error(std::string(kParameters) + "[[fusion]]\ntype = \"kalman\"\n") ==
          "f.toml:9: fusion type 'kalman' is not altitude (baro + radio) or ins_gnss");
    CHECK(config_error(good + "max_radio_height_m = -5\n") == "f.toml:12: max_radio_height_m must be positive");
    CHECK(config_error(good + "gnss_position_sigma_m = 3\n").find("unknown key 'gnss_position_sigma_m'") !=
          std::string::npos);
}
