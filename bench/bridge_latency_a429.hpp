#pragma once
// The bridge latency harness's measured part: N ARINC-429 converters (COBS framing) played onto ptys that
// `hilgate run` opens as serial ports, a label schedule at the full high-speed bus rate, and the reader of
// the republished words on N more ptys. Stamps go to bench/bridge_latency_match.hpp for matching.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "bench/bridge_latency_match.hpp"
#include "drivers/arinc429/framer_cobs.hpp"
#include "drivers/arinc429/label_db.hpp"

namespace hilgate::bench {

std::int64_t now_ns();  // CLOCK_MONOTONIC

struct Stream {
    const a429::LabelDef* def;
    unsigned sdi;
    double period_s;
    double next_s;
    std::uint32_t counter = 0;
    std::uint32_t modulo;  // distinct values the label carries: each word of a stream is unique for a while
};

struct Channel {
    int in_master = -1, in_slave = -1, out_master = -1, out_slave = -1;
    std::string in_path, out_path;
    std::vector<Stream> streams;
    std::vector<std::byte> pending;  // frames the pty had no room for yet (the converter's FIFO)
    std::size_t pending_off = 0;
    std::vector<Stamp> sent;  // t_ns filled when the frame's last byte was written
    std::size_t stamped = 0;
    std::uint64_t bytes_written = 0;
    std::uint64_t measure_first = 0, measure_end = 0;  // sent[] indices of the measured window
    std::vector<Stamp> received;
    a429::CobsTimestampFramer writer, reader;  // the sender's and the receiver's, one per thread
    std::uint64_t stalls = 0;
};

std::vector<Stream> load_schedule(const std::string& path);
double words_per_s(const std::vector<Stream>& schedule);
std::string octal(std::uint8_t label);

// `channels` pty pairs, each stream's phase drawn from `seed`, buffers sized for `seconds` of the schedule.
std::vector<Channel> make_channels(int channels, const std::vector<Stream>& schedule, double seconds,
                                   std::uint32_t seed);
void close_channels(std::vector<Channel>& channels);
// The [[bus]] and [[parameter]] tables: one parameter per stream, read on in-K, republished on out-K.
std::string a429_config(const std::vector<Channel>& channels);

void schedule_words(Channel& ch, double t_s);  // words due by t_s, framed into the pending buffer
void flush(Channel& ch);                       // one write per channel per tick
void receive_loop(std::vector<Channel>& channels, std::atomic<bool>& stop);

}  // namespace hilgate::bench
