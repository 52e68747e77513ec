#pragma once
// The bridge latency harness's bookkeeping (bench_bridge_latency --harness): words sent and received with
// their times, matched per label stream, and the statistics of a run.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "bench/bridge_latency_load.hpp"

namespace hilgate::bench {

struct Stamp {
    std::uint32_t word;
    std::int64_t t_ns;
};

struct RunResult {
    double p50_us = 0, p99_us = 0, p999_us = 0, max_us = 0, cpu_pct = 0, words_per_s = 0;
    std::uint64_t sent = 0, matched = 0, lost = 0, unexpected = 0, stalls = 0;
    std::uint64_t unexpected_outside =
        0;  // out before or after the measured window (stale streams, see match)
    std::string load_before, load_after;
    int exit_code = 0;
    std::int64_t first_lost_ns = 0, last_lost_ns = 0;
    double rss_mib = 0;                   // hilgate's VmHWM at the end of the measured window
    std::uint64_t bad_frames = 0;         // cut frames seen on the output (a short write by hilgate)
    std::vector<Stamp> lost_words;        // the first ones, for --keep
    std::vector<Stamp> unexpected_words;  // the first ones received in the window, for --keep
    std::vector<std::int64_t>
        lost_twins;                  // when a word equal to it came out, relative to its sending (-1: never)
    bool record = false;             // this run recorded to SQLite
    bool web = false;                // this run served the web console to --web-clients stream clients
    std::uint64_t web_bytes = 0;     // what those clients read
    bool summary_printed = false;    // hilgate's final summary ("VERDICT: …") is in its output
    bool stopped_by_signal = false;  // … and says the run ended on the harness's SIGINT
    LoadResult load;                 // the CAN / Modbus load beside the ARINC-429 channels
};

// Received words matched to sent ones per (label, SDI bits) stream, in order; latencies of the measured
// window. A received word with no twin sent before it is extra ("unexpected"): when every sent word is also
// matched, it is one hilgate added, a stale stream's republished value (the input paused for its interval).
// Unmatched words received outside the window [window_start_ns, window_end_ns] are counted apart: hilgate
// republishes a stream it has not heard from for its interval (before the first word, after the last).
inline void match(const std::vector<Stamp>& sent, const std::vector<Stamp>& received,
                  std::size_t measure_first, std::size_t measure_end, std::int64_t window_start_ns,
                  std::int64_t window_end_ns, std::vector<std::int64_t>& latencies, RunResult& r) {
    std::vector<std::vector<std::uint32_t>> by_key(1024);
    for (std::uint32_t i = 0; i < sent.size(); ++i) by_key[sent[i].word & 0x3FF].push_back(i);
    std::vector<std::size_t> next(1024, 0);
    std::vector<bool> seen(sent.size(), false);
    std::vector<std::int64_t> latency_of(sent.size(), 0);
    for (const Stamp& rx : received) {
        const auto& list = by_key[rx.word & 0x3FF];
        std::size_t& p = next[rx.word & 0x3FF];
        std::size_t q = p;
        // A word out before its twin went in is a substitute (a stream the bridge saw as stale), not a match.
        const auto is_twin = [&](std::size_t j) {
            return sent[list[j]].word == rx.word && sent[list[j]].t_ns != 0 && sent[list[j]].t_ns <= rx.t_ns;
        };
        while (q < list.size() && q < p + 256 && !is_twin(q)) ++q;
        if (q >= list.size() || !is_twin(q)) {
            if (rx.t_ns < window_start_ns || rx.t_ns > window_end_ns) {
                ++r.unexpected_outside;
            } else if (r.unexpected++ < 100) {
                r.unexpected_words.push_back(rx);
            }
            continue;
        }
        seen[list[q]] = true;
        latency_of[list[q]] = rx.t_ns - sent[list[q]].t_ns;
        p = q + 1;
    }
    for (std::size_t i = measure_first; i < measure_end; ++i) {
        ++r.sent;
        if (!seen[i]) {
            if (r.lost++ == 0 || sent[i].t_ns < r.first_lost_ns) r.first_lost_ns = sent[i].t_ns;
            r.last_lost_ns = std::max(r.last_lost_ns, sent[i].t_ns);
            if (r.lost_words.size() < 100) {
                r.lost_words.push_back({sent[i].word, sent[i].t_ns});
                const auto same = std::find_if(received.begin(), received.end(),
                                               [&](const Stamp& x) { return x.word == sent[i].word; });
                r.lost_twins.push_back(same == received.end() ? -1 : same->t_ns - sent[i].t_ns);
            }
            continue;
        }
        ++r.matched;
        latencies.push_back(latency_of[i]);
    }
}

inline double percentile(std::vector<std::int64_t>& v, double q) {
    if (v.empty()) return NAN;
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return static_cast<double>(v[k]) * 1e-3;
}

inline double median_of(std::vector<RunResult>& runs, double RunResult::*field) {
    std::vector<double> v;
    for (const auto& r : runs) v.push_back(r.*field);
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace hilgate::bench
