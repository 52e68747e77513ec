#include "bridge/a429/monitor_table.hpp"

#include <algorithm>

namespace hilgate::a429 {

std::string_view to_string(IntervalStatus s) {
    switch (s) {
        case IntervalStatus::unknown:
            return "-";
        case IntervalStatus::ok:
            return "ok";
        case IntervalStatus::too_fast:
            return "too_fast";
        case IntervalStatus::late:
            return "late";
        case IntervalStatus::stale:
            return "stale";
    }
    return "?";
}

MonitorTable::MonitorTable(const LabelDb::View& view, int timestamp_bits)
    : view_(view), stamp_mask_(timestamp_bits >= 32 ? 0xFFFFFFFFu : (1u << timestamp_bits) - 1u) {}

double MonitorTable::interval_ms(Stats& s, const ReceivedWord& w, std::int64_t host_us) const {
    if (w.timestamp_us && s.last_stamp)
        return static_cast<double>((*w.timestamp_us - *s.last_stamp) & stamp_mask_) / 1000.0;
    return static_cast<double>(host_us - s.last_host_us) / 1000.0;
}

void MonitorTable::add(const ReceivedWord& w, std::int64_t host_us) {
    if (!started_) {
        started_ = true;
        window_start_us_ = host_us;
    }
    const std::uint8_t label = label_of(w.word);
    const LabelDef* def = view_[label];
    const bool has_sdi = !def || def->has_sdi;
    const MonitorKey key{w.channel, label,
                         static_cast<std::int8_t>(has_sdi ? static_cast<int>(sdi_of(w.word)) : -1)};
    auto [it, fresh] = stats_.try_emplace(key);
    Stats& s = it->second;
    if (fresh) {
        s.row.key = key;
        s.row.def = def;
    } else {
        const double ms = interval_ms(s, w, host_us);
        auto widen = [ms](std::optional<double>& lo, std::optional<double>& hi) {
            lo = std::min(lo.value_or(ms), ms);
            hi = std::max(hi.value_or(ms), ms);
        };
        widen(s.row.min_interval_ms, s.row.max_interval_ms);
        widen(s.window_min_ms, s.window_max_ms);
    }
    ++s.row.count;
    ++s.window_count;
    if (!parity_ok(w.word)) ++s.row.parity_errors;
    s.row.last = decode(w.word, def);
    s.last_host_us = host_us;
    s.last_stamp = w.timestamp_us;
}

std::vector<MonitorRow> MonitorTable::snapshot(std::int64_t host_us) {
    const double window_s = static_cast<double>(host_us - window_start_us_) / 1e6;
    std::vector<MonitorRow> rows;
    rows.reserve(stats_.size());
    for (auto& [key, s] : stats_) {
        MonitorRow row = s.row;
        row.rate_hz = window_s > 0 ? static_cast<double>(s.window_count) / window_s : 0;
        row.since_last_ms = static_cast<double>(host_us - s.last_host_us) / 1000.0;
        const LabelDef* def = s.row.def;
        if (def && (def->max_interval_ms > 0 || def->min_interval_ms > 0)) {
            const double min_ms = def->min_interval_ms * (1 - kIntervalTolerance);
            const double max_ms = def->max_interval_ms * (1 + kIntervalTolerance);
            const bool has_max = def->max_interval_ms > 0;
            row.status = IntervalStatus::ok;
            if (s.window_min_ms && *s.window_min_ms < min_ms) row.status = IntervalStatus::too_fast;
            if (has_max && s.window_max_ms && *s.window_max_ms > max_ms) row.status = IntervalStatus::late;
            if (has_max && row.since_last_ms > max_ms) row.status = IntervalStatus::stale;
        }
        rows.push_back(row);
        s.window_count = 0;
        s.window_min_ms.reset();
        s.window_max_ms.reset();
    }
    window_start_us_ = host_us;
    return rows;
}

}  // namespace hilgate::a429
