#pragma once
// One campaign cell judged by the system under test: the bench runs live in real time (the engine of
// `hilgate run`, its buses opened, the cell's fault injected), and the cell's detection is the first time the
// SUT's output meets [sut] condition at or after the injection. The cell ends at that reaction, or window_s
// after the injection. Virtual buses are made anew for each cell: a SUT on a pty reopens it.
#include <cstdint>

#include "bridge/campaign/campaign_config.hpp"
#include "bridge/campaign/cell_judge.hpp"

namespace hilgate::campaign {

// c.sut must be set. `duration_s`: the campaign's limit on the cell.
CellResult judge_sut_cell(const CampaignConfig& c, const RowSpec& row, double magnitude, std::uint64_t seed,
                          double duration_s);

}  // namespace hilgate::campaign
