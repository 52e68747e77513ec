#pragma once
// What a campaign run leaves: JUnit XML as GitLab and Jenkins read it (a testsuite per target parameter, a
// testcase per cell, failure / error / skipped, evidence in system-out), JSON and SQLite with every cell and
// row (P_D, P_FA, the time-to-detect distribution), an HTML coverage matrix, and the journal --resume reads.
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "bridge/campaign/campaign_runner.hpp"

namespace hilgate::campaign {

std::string junit_xml(const CampaignConfig& c, const CampaignResult& r);
nlohmann::json campaign_json(const CampaignConfig& c, const CampaignResult& r);
void write_sqlite(const std::string& path, const CampaignConfig& c, const CampaignResult& r);
std::string coverage_html(const CampaignConfig& c, const CampaignResult& r);

// The journal: one JSON line per judged cell, appended as each finishes.
nlohmann::json cell_result_json(const CellResult& r);
CellResult cell_result_from_json(const nlohmann::json& j);
std::map<std::string, CellResult> read_journal(const std::string& path);  // missing file: empty

}  // namespace hilgate::campaign
