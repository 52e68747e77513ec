#pragma once
// The state behind `hilgate monitor a429`: per (channel, label, SDI) counts, rates, intervals against the
// label database's limits, the last value in engineering units and parity errors. Pure: the caller passes
// receive times (µs on its own monotonic clock), so tests run on virtual time.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "drivers/arinc429/codec.hpp"
#include "drivers/arinc429/framer.hpp"

namespace hilgate::a429 {

enum class IntervalStatus : std::uint8_t { unknown, ok, too_fast, late, stale };
std::string_view to_string(IntervalStatus s);

struct MonitorKey {
    std::uint8_t channel = 0;
    std::uint8_t label = 0;
    std::int8_t sdi = -1;  // -1: the label has no SDI (data in bits 9-10)
    auto operator<=>(const MonitorKey&) const = default;
};

struct MonitorRow {
    MonitorKey key;
    const LabelDef* def = nullptr;
    std::uint64_t count = 0;
    std::uint64_t parity_errors = 0;
    double rate_hz = 0;                     // over the last refresh window
    std::optional<double> min_interval_ms;  // over the whole run
    std::optional<double> max_interval_ms;
    double since_last_ms = 0;
    IntervalStatus status = IntervalStatus::unknown;
    Decoded last;
};

class MonitorTable {
  public:
    // Converter timestamps wrap at 2^timestamp_bits µs (31 for cobs, 32 for ascii); intervals use them when a
    // word has one, the host receive time otherwise.
    explicit MonitorTable(const LabelDb::View& view, int timestamp_bits = 31);

    void add(const ReceivedWord& word, std::int64_t host_us);
    // The rows in key order; starts a new rate / status window.
    std::vector<MonitorRow> snapshot(std::int64_t host_us);

    // Limits are judged with this slack: converter clocks, and host wake-ups when words carry no timestamp.
    static constexpr double kIntervalTolerance = 0.1;

  private:
    struct Stats {
        MonitorRow row;
        std::int64_t last_host_us = 0;
        std::optional<std::uint32_t> last_stamp;
        std::uint64_t window_count = 0;
        std::optional<double> window_min_ms, window_max_ms;
    };
    double interval_ms(Stats& s, const ReceivedWord& w, std::int64_t host_us) const;

    LabelDb::View view_;
    std::uint32_t stamp_mask_;
    std::map<MonitorKey, Stats> stats_;
    std::int64_t window_start_us_ = 0;
    bool started_ = false;
};

}  // namespace hilgate::a429
