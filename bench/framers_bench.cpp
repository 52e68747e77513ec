// In-memory decode throughput of each converter framing (words/s), and COBS decode plus conversion to
// engineering units through the label database. Streams are pre-encoded; fed in 4 KiB reads like a port.
#include <benchmark/benchmark.h>

#include <array>
#include <vector>

#include "drivers/arinc429/codec.hpp"
#include "drivers/arinc429/framer.hpp"

namespace {

using namespace hilgate::a429;

struct CountSink final : WordSink {
    std::uint64_t n = 0;
    Word x = 0;
    void on_word(const ReceivedWord& w) override {
        ++n;
        x ^= w.word;
    }
};

struct EngineeringSink final : WordSink {
    LabelDb::View view = LabelDb::builtin().view();
    std::array<BnrScale, 256> scale{};
    double sum = 0;
    EngineeringSink() {
        for (std::size_t i = 0; i < 256; ++i)
            if (view[i] && view[i]->encoding == Encoding::bnr) scale[i] = BnrScale::of(*view[i]);
    }
    void on_word(const ReceivedWord& w) override {
        const std::uint8_t label = label_of(w.word);
        if (view[label]) sum += scale[label](w.word);
    }
};

std::vector<std::byte> stream_for(const Framer& f, std::size_t words) {
    const auto view = LabelDb::builtin().view("adc");
    std::vector<Word> pool;
    for (const auto* def : view)
        if (def && def->encoding == Encoding::bnr) pool.push_back(*encode(*def, def->max_value() / 3));
    std::vector<std::byte> out;
    std::array<std::byte, 32> frame{};
    for (std::size_t i = 0; i < words; ++i) {
        const std::size_t n = f.encode({pool[i % pool.size()], static_cast<std::uint8_t>(i & 1 && f.name() != "sync7" &&
                                                                                          !f.name().starts_with("raw")),
                                        static_cast<std::uint32_t>(i * 1000)},
                                       frame);
        out.insert(out.end(), frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(n));
    }
    return out;
}

template <class Sink>
void decode(benchmark::State& state, const char* name) {
    auto framer = std::move(*make_framer(name));
    constexpr std::size_t kWords = 1 << 16;
    const auto stream = stream_for(*framer, kWords);
    Sink sink;
    const std::span<const std::byte> all(stream);
    for (auto _ : state) {
        for (std::size_t at = 0; at < all.size(); at += 4096) framer->feed(all.subspan(at, std::min<std::size_t>(4096, all.size() - at)), sink);
        benchmark::DoNotOptimize(sink);
    }
    if (framer->counters().words != kWords * state.iterations() || framer->counters().framing_errors != 0)
        state.SkipWithError("words lost in the benchmark stream");
    state.SetItemsProcessed(static_cast<std::int64_t>(kWords * state.iterations()));
    state.SetBytesProcessed(static_cast<std::int64_t>(stream.size() * state.iterations()));
}

void BM_decode_cobs(benchmark::State& s) { decode<CountSink>(s, "cobs"); }
void BM_decode_sync7(benchmark::State& s) { decode<CountSink>(s, "sync7"); }
void BM_decode_ascii(benchmark::State& s) { decode<CountSink>(s, "ascii"); }
void BM_decode_raw_le(benchmark::State& s) { decode<CountSink>(s, "raw-le"); }
void BM_decode_cobs_to_engineering(benchmark::State& s) { decode<EngineeringSink>(s, "cobs"); }

}  // namespace

BENCHMARK(BM_decode_cobs);
BENCHMARK(BM_decode_sync7);
BENCHMARK(BM_decode_ascii);
BENCHMARK(BM_decode_raw_le);
BENCHMARK(BM_decode_cobs_to_engineering);
BENCHMARK_MAIN();
