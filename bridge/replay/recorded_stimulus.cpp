#include "bridge/replay/recorded_stimulus.hpp"

#include <map>
#include <string>

namespace hilgate::replay {

RecordedStimulus::RecordedStimulus(record::Database& db, const config::BridgeConfig& config)
    : feeders_(config.parameters.size()), gated_(config.parameters.size(), false) {
    std::map<std::pair<std::string, std::string>, std::size_t> slot_of;
    std::map<std::string, std::size_t> device_of;
    for (std::size_t d = 0; d < config.stimuli.size(); ++d) {
        const auto& s = config.stimuli[d];
        device_of[s.name] = d;
        for (const auto& q : s.quantities) {
            models::BenchQuantity truth{};
            const bool settable = models::parse_bench_quantity(q.setpoint, truth);
            slot_of[{s.name, s.profile.quantities[q.profile_index].name}] = slots_.size();
            for (std::size_t p : q.feeds)
                if (!config.parameters[p].validate_while_unsettled) feeders_[p].push_back(slots_.size());
            slots_.push_back({d, q.readback_is_truth && settable, truth});
        }
    }
    running_.assign(config.stimuli.size(), false);
    if (slots_.empty() || !db.has_table("stimulus")) return;
    for (auto q = db.prepare("SELECT t_s, device, quantity, kind, actual, settle, text FROM stimulus WHERE kind IN "
                             "('readback', 'state') ORDER BY t_s, rowid");
         q.step();) {
        const auto device = device_of.find(q.text(1));
        if (device == device_of.end()) continue;  // a device this configuration does not have
        if (q.text(3) == "state") {
            rows_.push_back({q.real(0), kState, device->second, 0, q.text(6).starts_with("running")});
            continue;
        }
        const auto slot = slot_of.find({q.text(1), q.text(2)});
        if (slot != slot_of.end())
            rows_.push_back({q.real(0), slot->second, device->second, q.real(4), q.text(5) == "settled"});
    }
    update_gates();
}

void RecordedStimulus::advance(double t_s, engine::References& refs) {
    bool changed = false;
    for (; next_ < rows_.size() && rows_[next_].t_s <= t_s; ++next_) {
        const Row& r = rows_[next_];
        if (r.slot == kState) {
            changed |= running_[r.device] != r.settled_or_running;
            running_[r.device] = r.settled_or_running;
            continue;
        }
        Slot& s = slots_[r.slot];
        changed |= s.settled != r.settled_or_running;
        s.settled = r.settled_or_running;
        if (!s.is_truth) continue;
        refs.set_bench_value(s.truth, r.t_s, r.actual);
        ++applied_;
    }
    if (changed) update_gates();
}

void RecordedStimulus::update_gates() {
    for (std::size_t p = 0; p < feeders_.size(); ++p) {
        bool gate = false;
        for (std::size_t slot : feeders_[p]) gate |= !slots_[slot].settled || !running_[slots_[slot].device];
        gated_[p] = gate;
    }
}

}  // namespace hilgate::replay
