#include "bench/bridge_latency_a429.hpp"

#include <fcntl.h>
#include <pty.h>
#include <sys/epoll.h>
#include <termios.h>
#include <unistd.h>

#include <toml++/toml.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <sstream>
#include <stdexcept>

#include "drivers/arinc429/codec.hpp"

namespace hilgate::bench {

std::int64_t now_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

std::vector<Stream> load_schedule(const std::string& path) {
    const auto doc = toml::parse_file(path);
    const auto& db = a429::LabelDb::builtin();
    std::vector<Stream> out;
    for (const auto& node : *doc["stream"].as_array()) {
        const auto& t = *node.as_table();
        const std::string equipment = t["equipment"].value_or(std::string{});
        const double period_s = t["period_ms"].value_or(0.0) / 1000.0;
        std::vector<unsigned> sdis;
        if (const auto* list = t["sdi"].as_array())
            for (const auto& s : *list) sdis.push_back(static_cast<unsigned>(s.value_or(0)));
        for (const auto& l : *t["labels"].as_array()) {
            const auto label = a429::parse_label(l.value_or(std::string{}));
            const a429::LabelDef* def = label ? db.find(*label, equipment) : nullptr;
            if (!def || period_s <= 0)
                throw std::runtime_error(path + ": bad stream " + l.value_or(std::string{}));
            const double steps = std::floor(def->max_value() / def->resolution());
            const auto modulo = static_cast<std::uint32_t>(std::min(steps, 65536.0));
            if (sdis.empty()) out.push_back({def, 0, period_s, 0, 0, modulo});
            for (unsigned s : sdis) out.push_back({def, s, period_s, 0, 0, modulo});
        }
    }
    return out;
}

double words_per_s(const std::vector<Stream>& schedule) {
    double rate = 0;
    for (const auto& s : schedule) rate += 1.0 / s.period_s;
    return rate;
}

std::string octal(std::uint8_t label) {
    char b[4];
    std::snprintf(b, sizeof b, "%03o", label);
    return b;
}

namespace {

void open_pty(int& master, int& slave, std::string& path) {
    char name[64];
    if (openpty(&master, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    termios t{};
    tcgetattr(slave, &t);
    cfmakeraw(&t);
    tcsetattr(slave, TCSANOW, &t);
    fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
    path = name;
}

}  // namespace

std::vector<Channel> make_channels(int count, const std::vector<Stream>& schedule, double seconds,
                                   std::uint32_t seed) {
    std::vector<Channel> channels(static_cast<std::size_t>(count));
    std::mt19937 rng(seed);
    const auto capacity = static_cast<std::size_t>(words_per_s(schedule) * (seconds + 1) * 1.1);
    for (auto& ch : channels) {
        open_pty(ch.in_master, ch.in_slave, ch.in_path);
        open_pty(ch.out_master, ch.out_slave, ch.out_path);
        ch.streams = schedule;
        for (auto& s : ch.streams) s.next_s = std::uniform_real_distribution<double>(0, s.period_s)(rng);
        ch.sent.reserve(capacity);
        ch.received.reserve(capacity);
        ch.pending.reserve(65536);
    }
    return channels;
}

void close_channels(std::vector<Channel>& channels) {
    for (auto& ch : channels)
        close(ch.in_master), close(ch.in_slave), close(ch.out_master), close(ch.out_slave);
}

std::string a429_config(const std::vector<Channel>& channels) {
    static const char* kModels[] = {
        "adc.pressure_altitude_m",  "adc.cas_mps",   "baro.altitude_m", "ra.height_m", "hdg.heading_deg",
        "doppler.ground_speed_mps", "gnss.height_m", "ins.pitch_deg",   "ins.roll_deg"};
    std::ostringstream c;
    for (std::size_t k = 0; k < channels.size(); ++k)
        for (const auto& [name, path] : {std::pair{"in", channels[k].in_path}, {"out", channels[k].out_path}})
            c << "[[bus]]\nname = \"" << name << k << "\"\nkind = \"a429\"\nport = \"" << path
              << "\"\nbaud = 460800\nframing = \"cobs\"\n\n";
    std::size_t n = 0;
    for (std::size_t k = 0; k < channels.size(); ++k) {
        for (const auto& s : channels[k].streams) {
            std::string where =
                "label = \"" + octal(s.def->label) + "\", equipment = \"" + s.def->equipment + "\"";
            if (s.def->has_sdi) where += ", sdi = " + std::to_string(s.sdi);
            c << "[[parameter]]\nname = \"c" << k << "_" << s.def->name << "_" << s.sdi << "\"\nmodel = \""
              << kModels[n++ % std::size(kModels)] << "\"\non_failed = \"pass\"\nremove_bias = false\n"
              << "source = { bus = \"in" << k << "\", " << where << " }\npublish = { bus = \"out" << k
              << "\", " << where << " }\n\n";
        }
    }
    return c.str();
}

void schedule_words(Channel& ch, double t_s) {
    for (auto& s : ch.streams) {
        while (s.next_s <= t_s) {
            s.next_s += s.period_s;
            const double value = static_cast<double>(s.counter++ % s.modulo) * s.def->resolution();
            const auto word = a429::encode(*s.def, value, s.sdi);
            if (!word) throw std::runtime_error("cannot encode " + s.def->name);
            std::array<std::byte, a429::CobsTimestampFramer::kFrameBytes> f{};
            const auto us = static_cast<std::uint32_t>(t_s * 1e6) & 0x7FFFFFFFu;
            ch.writer.encode({*word, 0, us}, f);
            ch.pending.insert(ch.pending.end(), f.begin(), f.end());
            ch.sent.push_back({*word, 0});
        }
    }
}

void flush(Channel& ch) {
    if (ch.pending_off == ch.pending.size()) return;
    // Stamped before the write: the reader may see the bytes before write() returns to us (a preemption).
    const std::int64_t t = now_ns();
    const ssize_t n =
        ::write(ch.in_master, ch.pending.data() + ch.pending_off, ch.pending.size() - ch.pending_off);
    if (n <= 0) {
        ++ch.stalls;
        return;
    }
    if (static_cast<std::size_t>(n) < ch.pending.size() - ch.pending_off) ++ch.stalls;
    ch.pending_off += static_cast<std::size_t>(n);
    ch.bytes_written += static_cast<std::uint64_t>(n);
    const std::size_t complete = ch.bytes_written / a429::CobsTimestampFramer::kFrameBytes;
    for (; ch.stamped < complete; ++ch.stamped) ch.sent[ch.stamped].t_ns = t;
    if (ch.pending_off == ch.pending.size()) ch.pending.clear(), ch.pending_off = 0;
}

namespace {

struct ReceiveSink final : a429::WordSink {
    std::vector<Stamp>* out;
    std::int64_t t_ns = 0;
    void on_word(const a429::ReceivedWord& w) override { out->push_back({w.word, t_ns}); }
};

}  // namespace

void receive_loop(std::vector<Channel>& channels, std::atomic<bool>& stop) {
    const int ep = epoll_create1(EPOLL_CLOEXEC);
    for (std::size_t k = 0; k < channels.size(); ++k) {
        epoll_event ev{EPOLLIN, {.u64 = k}};
        epoll_ctl(ep, EPOLL_CTL_ADD, channels[k].out_master, &ev);
    }
    std::array<std::byte, 65536> buf;
    std::array<epoll_event, 16> events;
    ReceiveSink sink;
    while (!stop.load(std::memory_order_relaxed)) {
        const int n = epoll_wait(ep, events.data(), static_cast<int>(events.size()), 50);
        for (int i = 0; i < n; ++i) {
            Channel& ch = channels[events[i].data.u64];
            const ssize_t got = ::read(ch.out_master, buf.data(), buf.size());
            if (got <= 0) continue;
            sink.t_ns = now_ns();
            sink.out = &ch.received;
            ch.reader.feed(std::span(buf.data(), static_cast<std::size_t>(got)), sink);
        }
    }
    close(ep);
}

}  // namespace hilgate::bench
