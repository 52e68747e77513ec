// Decode to engineering units through the label database (issue target: >= 50 million words/s on one core).
#include <benchmark/benchmark.h>

#include <vector>

#include "drivers/arinc429/codec.hpp"

using namespace hilgate::a429;

namespace {

// A realistic mix: every BNR label of the built-in database, random values, in a 64 Ki-word ring.
std::vector<Word> traffic() {
    const auto& db = LabelDb::builtin();
    std::vector<const LabelDef*> bnr;
    for (const auto& def : db.entries())
        if (def.encoding == Encoding::bnr && db.view()[def.label] == &def) bnr.push_back(&def);
    std::vector<Word> words;
    std::uint64_t state = 42;
    for (int i = 0; i < 65536; ++i) {
        state = state * 6364136223846793005u + 1442695040888963407u;
        const LabelDef& def = *bnr[(state >> 33) % bnr.size()];
        const double unit = static_cast<double>(state >> 40) / static_cast<double>(1u << 24);
        words.push_back(*encode(def, def.min_value() + unit * (def.max_value() - def.min_value())));
    }
    return words;
}

// The frame path: one indexed lookup, precomputed scale, SSM and parity check per word.
void BM_DecodeEngineeringUnits(benchmark::State& state) {
    const auto words = traffic();
    const auto view = LabelDb::builtin().view();
    std::array<BnrScale, 256> scale{};
    for (int l = 0; l < 256; ++l)
        if (view[l] && view[l]->encoding == Encoding::bnr) scale[l] = BnrScale::of(*view[l]);
    double sum = 0;
    std::size_t valid = 0;
    for (auto _ : state) {
        for (const Word w : words) {
            const std::uint8_t label = label_of(w);
            const LabelDef* def = view[label];
            const bool ok = def && parity_ok(w) && ssm_valid(def->ssm[ssm_of(w)]);
            sum += scale[label](w);
            valid += ok;
        }
    }
    benchmark::DoNotOptimize(sum);
    benchmark::DoNotOptimize(valid);
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * words.size()));
}
BENCHMARK(BM_DecodeEngineeringUnits);

// The general decoder (what `hilgate a429 decode` and tools use): builds a full Decoded per word.
void BM_DecodeFull(benchmark::State& state) {
    const auto words = traffic();
    const auto view = LabelDb::builtin().view();
    double sum = 0;
    for (auto _ : state) {
        for (const Word w : words) {
            const Decoded d = decode(w, view[label_of(w)]);
            sum += d.value.value_or(0);
        }
    }
    benchmark::DoNotOptimize(sum);
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * words.size()));
}
BENCHMARK(BM_DecodeFull);

void BM_Encode(benchmark::State& state) {
    const LabelDef& def = *LabelDb::builtin().find(0203, "adc");
    double altitude = 0;
    Word sink = 0;
    for (auto _ : state) {
        altitude = altitude > 40000 ? 0 : altitude + 1.5;
        sink ^= *encode(def, altitude);
    }
    benchmark::DoNotOptimize(sink);
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_Encode);

}  // namespace

BENCHMARK_MAIN();
