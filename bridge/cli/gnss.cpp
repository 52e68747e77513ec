// `hilgate gnss solve FILE.json`: the seed's pseudorange equations solved for position, clock bias and (with
// rates) velocity and clock drift; contract in DESIGN.md "Contracts".
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bridge/cli/command.hpp"
#include "models/sensors/gnss.hpp"

namespace hilgate::cli {

std::string gnss_manual();

namespace {

using nlohmann::json;
namespace gnss = models::gnss;
namespace wgs84 = models::wgs84;

wgs84::Vec3 vec3(const json& j, const std::string& where) {
    if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
        throw UsageError(where + " must be an array of 3 numbers");
    return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

double number(const json& sat, const char* key, const std::string& where) {
    const auto it = sat.find(key);
    if (it == sat.end() || !it->is_number()) throw UsageError(where + " needs a number '" + key + "'");
    return it->get<double>();
}

gnss::SolveOptions parse_corrections(const json& doc) {
    gnss::SolveOptions options;
    const auto it = doc.find("corrections");
    if (it == doc.end()) return options;
    if (!it->is_array()) throw UsageError("'corrections' is an array of names");
    for (const auto& c : *it) {
        if (c == "earth_rotation")
            options.earth_rotation = true;
        else
            throw UsageError("correction " + c.dump() + " is not supported (only \"earth_rotation\")");
    }
    return options;
}

std::vector<gnss::Observation> parse_satellites(const json& doc) {
    for (const auto& [key, value] : doc.items())
        if (key != "satellites" && key != "corrections")
            throw UsageError("unknown key '" + key + "' in the input");
    const auto sats = doc.find("satellites");
    if (sats == doc.end() || !sats->is_array()) throw UsageError("the input needs a \"satellites\" array");
    std::vector<gnss::Observation> obs;
    std::size_t with_rate = 0;
    for (std::size_t i = 0; i < sats->size(); ++i) {
        const json& s = (*sats)[i];
        const std::string where =
            "satellite " + std::to_string(i) + (s.contains("id") ? " (" + s["id"].dump() + ")" : "");
        if (!s.is_object()) throw UsageError(where + " is not an object");
        for (const auto& [key, value] : s.items())
            if (key != "id" && key != "position_m" && key != "velocity_mps" && key != "pseudorange_m" &&
                key != "pseudorange_rate_mps")
                throw UsageError(where + ": unknown key '" + key + "'");
        gnss::Observation o;
        if (!s.contains("position_m")) throw UsageError(where + " needs 'position_m'");
        o.position_m = vec3(s["position_m"], where + " position_m");
        o.pseudorange_m = number(s, "pseudorange_m", where);
        if (s.contains("pseudorange_rate_mps")) {
            o.pseudorange_rate_mps = number(s, "pseudorange_rate_mps", where);
            o.has_rate = true;
            ++with_rate;
        }
        if (s.contains("velocity_mps")) o.velocity_mps = vec3(s["velocity_mps"], where + " velocity_mps");
        obs.push_back(o);
    }
    if (with_rate != 0 && with_rate != obs.size())
        throw UsageError("pseudorange_rate_mps is given for " + std::to_string(with_rate) + " of " +
                         std::to_string(obs.size()) + " satellites: give it for all or none");
    return obs;
}

json to_json(const gnss::Solution& s) {
    const auto g = wgs84::geodetic_from_ecef(s.position_m);
    json out;
    out["position_m"] = {s.position_m[0], s.position_m[1], s.position_m[2]};
    out["lat_deg"] = g.lat_rad / wgs84::kDeg;
    out["lon_deg"] = g.lon_rad / wgs84::kDeg;
    out["height_m"] = g.height_m;
    out["clock_bias_m"] = s.clock_bias_m;
    if (s.has_velocity) {
        out["velocity_mps"] = {s.velocity_mps[0], s.velocity_mps[1], s.velocity_mps[2]};
        out["clock_drift_mps"] = s.clock_drift_mps;
    }
    out["gdop"] = s.gdop;
    out["pdop"] = s.pdop;
    out["hdop"] = s.hdop;
    out["vdop"] = s.vdop;
    out["tdop"] = s.tdop;
    out["residuals_m"] =
        std::vector<double>(s.residuals_m.begin(), s.residuals_m.begin() + static_cast<long>(s.count));
    out["iterations"] = s.iterations;
    return out;
}

int solve_file(const std::string& path) {
    std::stringstream text;
    if (path == "-") {
        text << std::cin.rdbuf();
    } else {
        std::ifstream in(path);
        if (!in) throw UsageError("cannot open '" + path + "'");
        text << in.rdbuf();
    }
    json doc;
    try {
        doc = json::parse(text.str());
    } catch (const json::parse_error& e) {
        throw UsageError(path + ": not JSON: " + e.what());
    }
    if (!doc.is_object()) throw UsageError(path + ": the input is a JSON object");
    const auto options = parse_corrections(doc);
    const auto obs = parse_satellites(doc);
    gnss::SolveError error{};
    const auto sol = gnss::solve(obs, &error, {0.0, 0.0, 0.0}, options);
    if (!sol)
        throw UsageError(std::string(gnss::to_string(error)) + " (" + std::to_string(obs.size()) +
                         " satellites)");
    std::cout << to_json(*sol).dump() << '\n';
    return 0;
}

}  // namespace

int run_gnss(int argc, char** argv) {
    if (argc >= 2 && (std::string_view(argv[1]) == "--help" || std::string_view(argv[1]) == "-h")) {
        std::cout << gnss_manual();
        return 0;
    }
    if (argc < 2 || std::string_view(argv[1]) != "solve")
        throw UsageError("usage: hilgate gnss solve FILE.json (see `hilgate help gnss`)");
    CLI::App app("hilgate gnss solve");
    std::string file;
    app.add_option("FILE", file, "JSON with the satellites (- = stdin)")->required();
    if (!parse(app, argc - 1, argv + 1, gnss_manual())) return 0;
    return solve_file(file);
}

std::string gnss_manual() {
    return R"(NAME
  hilgate gnss solve - position, clock bias, velocity and DOPs from satellite pseudoranges

SYNOPSIS
  hilgate gnss solve FILE.json      (FILE = - reads standard input)

DESCRIPTION
  Input: {"satellites":[{"id":"G01","position_m":[x,y,z],"velocity_mps":[vx,vy,vz],
  "pseudorange_m":p,"pseudorange_rate_mps":r}, ...]} in ECEF (WGS-84); id, velocity and rate are optional
  (a missing velocity is zero; rates are given for all satellites or none). The solver uses the seed's
  equations as they stand: D_i = |r_i - r| + c*dt by iterative least squares from the Earth's centre, and with
  rates D_i' = (r_i - r).(v_i - v)/R_i + dD' solved linearly for velocity and clock drift. No Earth-rotation,
  ionosphere or troposphere terms unless "corrections": ["earth_rotation"] asks for the Sagnac rotation.
  Output: one JSON object with position_m, lat_deg, lon_deg, height_m, clock_bias_m, (velocity_mps,
  clock_drift_mps), gdop, pdop, hdop, vdop, tdop, residuals_m (post-fit, in input order), iterations.

EXAMPLES
  hilgate gnss solve epoch.json
  python3 make_epoch.py | hilgate gnss solve -

EXIT STATUS
  0 solved; 2 bad input, fewer than 4 satellites, singular geometry or no convergence
)";
}

}  // namespace hilgate::cli
