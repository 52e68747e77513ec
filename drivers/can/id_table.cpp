#include "drivers/can/id_table.hpp"

namespace hilgate::can {

void IdTable::add(const CanFrame& f) {
    ++frames_;
    const std::uint64_t key = (f.extended ? 1ull << 32 : 0) | f.id;
    auto [it, fresh] = rows_.try_emplace(key);
    IdRow& row = it->second;
    if (fresh) {
        row.id = f.id;
        row.extended = f.extended;
        row.message = map_ ? map_->find(f.id, f.extended) : nullptr;
        if (row.message) row.signals.resize(row.message->signals.size());
    }
    ++row.count;
    row.last = f;
    if (row.message) decode_message(*row.message, f, row.signals);
    if (!canaerospace_ || f.extended) return;
    const auto m = canas::parse(f);
    row.canas_valid = m.has_value();
    if (!m) {
        ++row.decode_errors;
        return;
    }
    row.canas_message = *m;
    row.parameter = canas::find_parameter(m->id);
    const auto v = canas::value_of(*m);
    row.canas_value = v ? std::optional(*v) : std::nullopt;
    if (!v) ++row.decode_errors;
    checker_.check(m->id, m->message_code);
    row.canas_lost = checker_.lost(m->id);
    row.canas_repeated = checker_.repeated(m->id);
}

void IdTable::refresh(std::int64_t now_ns) {
    const double dt_s = last_refresh_ns_ > 0 ? static_cast<double>(now_ns - last_refresh_ns_) * 1e-9 : 0.0;
    for (auto& [key, row] : rows_) {
        row.rate_hz = dt_s > 0 ? static_cast<double>(row.count - row.count_at_refresh) / dt_s : 0.0;
        row.count_at_refresh = row.count;
    }
    last_refresh_ns_ = now_ns;
}

}  // namespace hilgate::can
