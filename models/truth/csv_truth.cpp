#include "models/truth/csv_truth.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string_view>

#include "models/truth/wgs84.hpp"

namespace hilgate::models {
namespace {
using wgs84::kDeg;

enum Column {
    kTime,
    kLat,
    kLon,
    kHeight,
    kVn,
    kVe,
    kVd,
    kHeading,
    kPitch,
    kRoll,
    kWindN,
    kWindE,
    kTerrain,
    kVariation,
    kOtherLat,
    kOtherLon,
    kOtherHeight,
    kColumns
};
constexpr std::string_view kNames[kColumns] = {"t_s",
                                               "latitude_deg",
                                               "longitude_deg",
                                               "height_m",
                                               "velocity_north_mps",
                                               "velocity_east_mps",
                                               "velocity_down_mps",
                                               "heading_deg",
                                               "pitch_deg",
                                               "roll_deg",
                                               "wind_north_mps",
                                               "wind_east_mps",
                                               "terrain_height_m",
                                               "magnetic_variation_deg",
                                               "other_latitude_deg",
                                               "other_longitude_deg",
                                               "other_height_m"};

std::vector<std::string_view> split(std::string_view line) {
    std::vector<std::string_view> out;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = line.find(',', start);
        std::string_view cell =
            line.substr(start, comma == std::string_view::npos ? line.npos : comma - start);
        while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
        while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t' || cell.back() == '\r'))
            cell.remove_suffix(1);
        out.push_back(cell);
        if (comma == std::string_view::npos) break;
        start = comma + 1;
    }
    return out;
}

double lerp_angle(double a, double b, double f) {
    return a + wgs84::wrap_pi(b - a) * f;
}
}  // namespace

CsvTruth CsvTruth::from_file(const std::string& path, AtmosphereConditions atmosphere, double start_utc_s) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ":0: cannot open the truth CSV file");
    return CsvTruth(in, path, atmosphere, start_utc_s);
}

CsvTruth::CsvTruth(std::istream& in, const std::string& name, AtmosphereConditions atmosphere,
                   double start_utc_s)
    : atmosphere_(atmosphere) {
    std::string line;
    int line_no = 0;
    auto fail = [&](const std::string& msg) {
        throw std::runtime_error(name + ":" + std::to_string(line_no) + ": " + msg);
    };
    while (std::getline(in, line)) {
        ++line_no;
        if (!line.empty() && line[0] != '#') break;
    }
    int index[kColumns];
    std::fill(std::begin(index), std::end(index), -1);
    const auto header = split(line);
    for (std::size_t i = 0; i < header.size(); ++i) {
        std::string_view h = header[i];
        if (h.starts_with("truth.")) h.remove_prefix(6);
        for (int c = 0; c < kColumns; ++c)
            if (h == kNames[c]) index[c] = static_cast<int>(i);
    }
    for (int c : {kTime, kLat, kLon, kHeight})
        if (index[c] < 0) fail("missing column '" + std::string(kNames[c]) + "'");
    while (std::getline(in, line)) {
        ++line_no;
        if (line.empty() || line[0] == '#') continue;
        const auto cells = split(line);
        double v[kColumns];
        bool have[kColumns];
        for (int c = 0; c < kColumns; ++c) {
            have[c] = false;
            v[c] = 0.0;
            if (index[c] < 0 || static_cast<std::size_t>(index[c]) >= cells.size()) continue;
            const auto cell = cells[static_cast<std::size_t>(index[c])];
            if (cell.empty()) continue;
            const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), v[c]);
            if (r.ec != std::errc() || r.ptr != cell.data() + cell.size())
                fail("column '" + std::string(kNames[c]) + "': not a number: '" + std::string(cell) + "'");
            have[c] = true;
        }
        for (int c : {kTime, kLat, kLon, kHeight})
            if (!have[c]) fail("empty '" + std::string(kNames[c]) + "'");
        if (!rows_.empty() && !(v[kTime] > rows_.back().t_s)) fail("t_s must increase from row to row");
        TruthState s;
        s.t_s = v[kTime];
        s.utc_s = start_utc_s + v[kTime];
        s.lat_rad = v[kLat] * kDeg;
        s.lon_rad = v[kLon] * kDeg;
        s.height_m = v[kHeight];
        s.v_north_mps = v[kVn];
        s.v_east_mps = v[kVe];
        s.v_down_mps = v[kVd];
        s.heading_rad = v[kHeading] * kDeg;
        s.pitch_rad = v[kPitch] * kDeg;
        s.roll_rad = v[kRoll] * kDeg;
        s.wind_north_mps = v[kWindN];
        s.wind_east_mps = v[kWindE];
        s.terrain_height_m = v[kTerrain];
        s.magnetic_variation_rad = v[kVariation] * kDeg;
        s.other_lat_rad = v[kOtherLat] * kDeg;
        s.other_lon_rad = v[kOtherLon] * kDeg;
        s.other_height_m = v[kOtherHeight];
        rows_.push_back(s);
    }
    if (rows_.size() < 2) fail("a truth CSV needs at least two rows");
    const double t0 = rows_.front().t_s;
    for (auto& r : rows_) r.t_s -= t0;
    derive_missing(index[kVn] >= 0 && index[kVe] >= 0, index[kHeading] >= 0);
}

void CsvTruth::derive_missing(bool have_velocity, bool have_heading) {
    const std::size_t n = rows_.size();
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 < n ? i + 1 : i;
        const TruthState& ra = rows_[a];
        const TruthState& rb = rows_[b];
        const double dt = rb.t_s - ra.t_s;
        TruthState& r = rows_[i];
        if (!have_velocity) {
            const auto d = wgs84::ned_between({ra.lat_rad, ra.lon_rad, ra.height_m},
                                              {rb.lat_rad, rb.lon_rad, rb.height_m});
            r.v_north_mps = d[0] / dt;
            r.v_east_mps = d[1] / dt;
            r.v_down_mps = d[2] / dt;
        }
        if (!have_heading)
            r.heading_rad = std::atan2(r.v_east_mps - r.wind_east_mps, r.v_north_mps - r.wind_north_mps);
        r.heading_rad = wgs84::wrap_two_pi(r.heading_rad);
    }
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 < n ? i + 1 : i;
        const double dt = rows_[b].t_s - rows_[a].t_s;
        const TruthState& ra = rows_[a];
        const TruthState& rb = rows_[b];
        TruthState& r = rows_[i];
        r.a_north_mps2 = (rb.v_north_mps - ra.v_north_mps) / dt;
        r.a_east_mps2 = (rb.v_east_mps - ra.v_east_mps) / dt;
        r.a_down_mps2 = (rb.v_down_mps - ra.v_down_mps) / dt;
        const double psi_dot = wgs84::wrap_pi(rb.heading_rad - ra.heading_rad) / dt;
        const double theta_dot = (rb.pitch_rad - ra.pitch_rad) / dt;
        const double phi_dot = wgs84::wrap_pi(rb.roll_rad - ra.roll_rad) / dt;
        r.heading_rate_radps = psi_dot;
        r.pitch_angle_rate_radps = theta_dot;
        r.roll_angle_rate_radps = phi_dot;
    }
    for (auto& r : rows_) complete_truth(r, atmosphere_);
}

TruthState CsvTruth::at(double t_s) {
    if (t_s <= 0.0) return rows_.front();
    if (t_s >= rows_.back().t_s) {
        TruthState s = rows_.back();
        s.utc_s += t_s - s.t_s;
        s.t_s = t_s;
        return s;
    }
    if (hint_ + 1 >= rows_.size() || rows_[hint_].t_s > t_s) hint_ = 0;
    while (rows_[hint_ + 1].t_s <= t_s) ++hint_;
    const TruthState& a = rows_[hint_];
    const TruthState& b = rows_[hint_ + 1];
    const double f = (t_s - a.t_s) / (b.t_s - a.t_s);
    auto lin = [f](double x, double y) { return x + (y - x) * f; };
    TruthState s = a;
    s.t_s = t_s;
    s.utc_s = lin(a.utc_s, b.utc_s);
    s.lat_rad = lin(a.lat_rad, b.lat_rad);
    s.lon_rad = lerp_angle(a.lon_rad, b.lon_rad, f);
    s.height_m = lin(a.height_m, b.height_m);
    s.v_north_mps = lin(a.v_north_mps, b.v_north_mps);
    s.v_east_mps = lin(a.v_east_mps, b.v_east_mps);
    s.v_down_mps = lin(a.v_down_mps, b.v_down_mps);
    s.heading_rad = wgs84::wrap_two_pi(lerp_angle(a.heading_rad, b.heading_rad, f));
    s.pitch_rad = lin(a.pitch_rad, b.pitch_rad);
    s.roll_rad = lerp_angle(a.roll_rad, b.roll_rad, f);
    s.wind_north_mps = lin(a.wind_north_mps, b.wind_north_mps);
    s.wind_east_mps = lin(a.wind_east_mps, b.wind_east_mps);
    s.terrain_height_m = lin(a.terrain_height_m, b.terrain_height_m);
    s.other_lat_rad = lin(a.other_lat_rad, b.other_lat_rad);
    s.other_lon_rad = lerp_angle(a.other_lon_rad, b.other_lon_rad, f);
    s.other_height_m = lin(a.other_height_m, b.other_height_m);
    complete_truth(s, atmosphere_);
    return s;
}

}  // namespace hilgate::models
