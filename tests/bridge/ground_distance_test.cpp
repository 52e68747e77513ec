// Latitude and longitude residuals and sigmas read as metres on the ground, in the live status table and in
// the report, against WGS-84 figures from published tables (not from the code under test).
#include <doctest/doctest.h>

#include <sstream>
#include <string>

#include "bridge/config/bridge_config.hpp"
#include "bridge/engine/engine.hpp"
#include "bridge/engine/status_view.hpp"
#include "bridge/report/html_report.hpp"
#include "bridge/validate/ground_distance.hpp"
#include "tests/bridge/record_fixture.hpp"

using namespace hilgate;

TEST_CASE("ground distance: WGS-84 metres per degree of latitude and longitude") {
    using validate::PositionAxis;
    // Degree lengths on WGS-84 (e.g. the NGA / Wikipedia "length of a degree" table).
    CHECK(validate::metres_per_degree(PositionAxis::latitude, 0) == doctest::Approx(110574.3).epsilon(1e-5));
    CHECK(validate::metres_per_degree(PositionAxis::latitude, 45) == doctest::Approx(111132.0).epsilon(1e-5));
    CHECK(validate::metres_per_degree(PositionAxis::latitude, 90) == doctest::Approx(111694.0).epsilon(1e-5));
    CHECK(validate::metres_per_degree(PositionAxis::longitude, 0) == doctest::Approx(111319.5).epsilon(1e-5));
    CHECK(validate::metres_per_degree(PositionAxis::longitude, 60) == doctest::Approx(55800.0).epsilon(1e-4));
    CHECK(validate::position_axis("gnss.latitude_deg") == PositionAxis::latitude);
    CHECK(validate::position_axis("ins.longitude_deg") == PositionAxis::longitude);
    CHECK(validate::position_axis("adc.pressure_altitude_m") == PositionAxis::none);
    CHECK(validate::latitude_model_of("ins.longitude_deg") == "ins.latitude_deg");
    CHECK(validate::metres_text(PositionAxis::latitude, 45.0, 1e-4, 10) == "   11.11 m");
    CHECK_FALSE(validate::metres_text(PositionAxis::longitude, std::nullopt, 1e-4, 10));
    CHECK_FALSE(validate::metres_text(PositionAxis::none, 45.0, 1e-4, 10));
}

namespace {

// The row of `parameter` in the status table, split into its columns.
std::vector<std::string> row_of(const std::string& table, const std::string& parameter) {
    std::istringstream lines(table);
    for (std::string line; std::getline(lines, line);) {
        if (line.rfind(parameter + " ", 0) != 0) continue;
        std::istringstream words(line);
        std::vector<std::string> out;
        for (std::string w; words >> w;) out.push_back(w);
        return out;
    }
    return {};
}

}  // namespace

TEST_CASE("status table: GNSS latitude and longitude residual and sigma in metres, other rows as before") {
    record::test::TempDir dir;
    const std::string text = R"([bench]
name = "ground"
speed = 50
duration_s = 20

[[bus]]
name = "nav-429"
kind = "a429"
pty = ")" + dir.path + R"(/a429-nav"
emulate = true

[[sensor]]
name = "gnss"
type = "gnss"
seed = 16

[[parameter]]
name = "gnss_latitude"
model = "gnss.latitude_deg"
source = { bus = "nav-429", label = "110", equipment = "gnss" }

[[parameter]]
name = "gnss_longitude"
model = "gnss.longitude_deg"
source = { bus = "nav-429", label = "111", equipment = "gnss" }

[[parameter]]
name = "gnss_altitude"
model = "gnss.height_m"
source = { bus = "nav-429", label = "076", equipment = "gnss" }
)";
    const auto config =
        config::parse_bridge_config(toml::parse(text, std::string_view("ground.toml")), "ground.toml");
    engine::RunOptions options;
    options.live_status = false;
    engine::Engine e(config, options);
    e.run();
    const std::string table = engine::status_table(e);
    // parameter, measured, reference, residual, [m], sigma, [m], ratio ...
    for (const char* name : {"gnss_latitude", "gnss_longitude"}) {
        const auto row = row_of(table, name);
        INFO(table);
        REQUIRE(row.size() >= 8);
        CHECK(row[1].find('.') == row[1].size() - 7);  // measured with 6 decimals: 0.000001 deg is 0.1 m
        CHECK(row[4] == "m");
        CHECK(row[6] == "m");
        const double sigma_m = std::stod(row[5]);
        CHECK(sigma_m > 0.5);  // a GNSS position sigma is metres, not 0.000
        CHECK(sigma_m < 100);
    }
    const auto altitude = row_of(table, "gnss_altitude");
    REQUIRE(altitude.size() >= 6);
    CHECK(altitude[4] != "m");
    CHECK(altitude[1].find('.') == altitude[1].size() - 4);  // metres, 3 decimals as before
    CHECK(altitude[3].find('.') == altitude[3].size() - 4);
    CHECK(altitude[4].find('.') == altitude[4].size() - 4);
}

TEST_CASE("report: latitude and longitude RMS residual and sigma in metres at the run's latitude") {
    report::RunData run;
    for (const char* axis : {"latitude", "longitude"}) {
        report::ParameterData p;
        p.info.idx = static_cast<int>(run.parameters.size());
        p.info.name = std::string("gnss_") + axis;
        p.info.model = std::string("gnss.") + axis + "_deg";
        p.info.sensor = "gnss";
        p.info.unit = "deg";
        report::Bucket b;
        b.n = 1;
        b.expected_min = b.expected_max = axis == std::string("latitude") ? 50.0 : 30.0;
        p.buckets.push_back(b);
        for (int i = 0; i < 10; ++i) p.stats.add(i % 2 ? 1e-4 : -1e-4, 5e-5, 5);
        run.parameters.push_back(p);
    }
    const std::string html = report::html_report(run, {});
    // At 50 deg: 1 deg of latitude 111,229 m, of longitude 71,696 m (WGS-84 tables).
    CHECK(html.find(">11.12 m<") != std::string::npos);  // latitude RMS residual 1e-4 deg
    CHECK(html.find(">5.56 m<") != std::string::npos);   // latitude RMS sigma 5e-5 deg
    CHECK(html.find(">7.17 m<") != std::string::npos);   // longitude at the latitude parameter's 50 deg
    CHECK(html.find(">3.58 m<") != std::string::npos);
}
