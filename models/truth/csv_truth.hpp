#pragma once
// Truth from a recorded time series (CSV with a header). Required columns: t_s, latitude_deg, longitude_deg,
// height_m. Optional: velocity_{north,east,down}_mps (else differentiated from position), heading_deg,
// pitch_deg, roll_deg (heading defaults to the track), wind_{north,east}_mps, terrain_height_m,
// magnetic_variation_deg, other_{latitude_deg,longitude_deg,height_m}. A `truth.` prefix on names is
// accepted, so `hilgate simulate` output can drive a run. Values are interpolated linearly (angles the short
// way round); rates and accelerations come from differences between rows.
#include <istream>
#include <string>
#include <vector>

#include "models/truth/truth_state.hpp"

namespace hilgate::models {

class CsvTruth final : public TruthSource {
  public:
    // Throws std::runtime_error "name:line: what is wrong" on a malformed file.
    CsvTruth(std::istream& in, const std::string& name, AtmosphereConditions atmosphere = {},
             double start_utc_s = 1782900000.0);
    static CsvTruth from_file(const std::string& path, AtmosphereConditions atmosphere = {},
                              double start_utc_s = 1782900000.0);

    TruthState at(double t_s) override;
    double duration_s() const override { return rows_.empty() ? 0.0 : rows_.back().t_s - rows_.front().t_s; }
    std::size_t rows() const { return rows_.size(); }

  private:
    void derive_missing(bool have_velocity, bool have_heading);
    std::vector<TruthState> rows_;
    AtmosphereConditions atmosphere_;
    std::size_t hint_ = 0;
};

}  // namespace hilgate::models
