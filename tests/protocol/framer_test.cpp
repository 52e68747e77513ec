// Every framer against hand-built byte streams (layouts from drivers/arinc429/framer_*.hpp), whole, split at
// every point and one byte at a time, with garbage in between.
#include <doctest/doctest.h>

#include <initializer_list>
#include <vector>

#include "drivers/arinc429/cobs.hpp"
#include "drivers/arinc429/framer.hpp"

using namespace hilgate::a429;

namespace {

struct Collect final : WordSink {
    std::vector<ReceivedWord> words;
    void on_word(const ReceivedWord& w) override { words.push_back(w); }
};

std::vector<std::byte> bytes(std::initializer_list<int> values) {
    std::vector<std::byte> out;
    for (int v : values) out.push_back(static_cast<std::byte>(v));
    return out;
}
std::vector<std::byte> text(std::string_view s) {
    std::vector<std::byte> out;
    for (char c : s) out.push_back(static_cast<std::byte>(c));
    return out;
}
std::vector<std::byte> cat(std::initializer_list<std::vector<std::byte>> parts) {
    std::vector<std::byte> out;
    for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
    return out;
}

std::unique_ptr<Framer> framer(std::string_view name, FramerOptions options = {}) {
    auto f = make_framer(name, options);
    REQUIRE(f.has_value());
    return std::move(*f);
}

// Feeds `stream` in chunks of `chunk` bytes (0 = all at once) and returns what came out.
std::vector<ReceivedWord> run(Framer& f, const std::vector<std::byte>& stream, std::size_t chunk = 0) {
    Collect sink;
    const std::span<const std::byte> all(stream);
    if (chunk == 0) chunk = stream.size() ? stream.size() : 1;
    for (std::size_t at = 0; at < all.size(); at += chunk)
        f.feed(all.subspan(at, std::min(chunk, all.size() - at)), sink);
    return sink.words;
}

// Same result for every chunk size and for a split at every position.
void check_all_splits(std::string_view name, const std::vector<std::byte>& stream,
                      const std::vector<ReceivedWord>& expected, FramerOptions options = {}) {
    for (std::size_t chunk = 0; chunk <= stream.size(); ++chunk) {
        auto f = framer(name, options);
        const auto got = run(*f, stream, chunk);
        CAPTURE(chunk);
        REQUIRE(got.size() == expected.size());
        for (std::size_t i = 0; i < got.size(); ++i) {
            CHECK(got[i].word == expected[i].word);
            CHECK(got[i].channel == expected[i].channel);
            CHECK(got[i].timestamp_us == expected[i].timestamp_us);
        }
    }
    for (std::size_t cut = 1; cut < stream.size(); ++cut) {
        auto f = framer(name, options);
        Collect sink;
        f->feed(std::span(stream).first(cut), sink);
        f->feed(std::span(stream).subspan(cut), sink);
        CAPTURE(cut);
        CHECK(sink.words.size() == expected.size());
    }
}

// Label 203 in wire order (0x83 reversed = 0xC1) with odd parity: popcount(0xE57E40C1) = 15.
constexpr Word kAlt = 0xE57E40C1;

}  // namespace

TEST_CASE("cobs: hand-stuffed records, one without and one with zero bytes") {
    // channel 1, t = 0x123456 µs: stamp 0x80123456 LE = 56 34 12 80; word LE = C1 40 7E E5; no zero -> code
    // 09
    const auto a = bytes({0x09, 0x56, 0x34, 0x12, 0x80, 0xC1, 0x40, 0x7E, 0xE5, 0x00});
    // channel 0, t = 0x100: record 00 01 00 00 C1 40 7E E5 -> 01 | 02 01 | 01 | 05 C1 40 7E E5
    const auto b = bytes({0x01, 0x02, 0x01, 0x01, 0x05, 0xC1, 0x40, 0x7E, 0xE5, 0x00});
    const std::vector<ReceivedWord> expected{{kAlt, 1, 0x123456u}, {kAlt, 0, 0x100u}};
    check_all_splits("cobs", cat({bytes({0x00}), a, b}), expected);

    auto f = framer("cobs");
    run(*f, cat({bytes({0x00}), a, b}));
    CHECK(f->counters().words == 2);
    CHECK(f->counters().framing_errors == 0);
    CHECK(f->counters().garbage_bytes == 0);
}

TEST_CASE("cobs: bytes before the first delimiter are a cut frame, counted as garbage only") {
    const auto a = bytes({0x09, 0x56, 0x34, 0x12, 0x80, 0xC1, 0x40, 0x7E, 0xE5, 0x00});
    auto f = framer("cobs");
    const auto got = run(*f, cat({bytes({0x7E, 0xE5, 0x00}), a}));
    REQUIRE(got.size() == 1);
    CHECK(got[0].timestamp_us == 0x123456u);
    CHECK(f->counters().garbage_bytes == 2);
    CHECK(f->counters().framing_errors == 0);
}

TEST_CASE("cobs: a whole first frame needs no leading delimiter") {
    auto f = framer("cobs");
    const auto got = run(*f, bytes({0x09, 0x56, 0x34, 0x12, 0x80, 0xC1, 0x40, 0x7E, 0xE5, 0x00}));
    REQUIRE(got.size() == 1);
    CHECK(got[0].word == kAlt);
    CHECK(f->counters().garbage_bytes == 0);
    auto g = framer("cobs");  // joined a runaway frame: its first 9 bytes must not pass for a record
    CHECK(run(*g, bytes({0x09, 0x56, 0x34, 0x12, 0x80, 0xC1, 0x40, 0x7E, 0xE5, 0x11, 0x00})).empty());
    CHECK(g->counters().garbage_bytes == 10);
}

TEST_CASE("cobs: garbage inside a frame loses that frame only and is counted") {
    const auto good = bytes({0x09, 0x56, 0x34, 0x12, 0x80, 0xC1, 0x40, 0x7E, 0xE5, 0x00});
    const auto short_frame = bytes({0x05, 0x11, 0x22, 0x00});  // 3 bytes: wrong length
    const auto bad_code =
        bytes({0x0A, 0x56, 0x34, 0x12, 0x80, 0xC1, 0x40, 0x7E, 0xE5, 0x00});      // code past end
    const auto runaway = bytes({0x09, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 0x00});  // 12 bytes, delimiter lost
    const auto stream = cat({bytes({0x00}), good, short_frame, good, bad_code, good, runaway, good});
    std::vector<ReceivedWord> expected(4, ReceivedWord{kAlt, 1, 0x123456u});
    check_all_splits("cobs", stream, expected);
    auto f = framer("cobs");
    run(*f, stream, 1);
    CHECK(f->counters().words == 4);
    CHECK(f->counters().framing_errors == 2);
    CHECK(f->counters().overruns == 1);
    CHECK(f->counters().garbage_bytes == 3 + 9 + 12);
}

TEST_CASE("cobs: big-endian word option, readable label order and bad parity") {
    // word bytes E5 7E 40 83 big-endian = 0xE57E4083: readable order, label byte 0x83 = 203 -> wire
    // 0xE57E40C1
    const auto a = bytes({0x09, 0x56, 0x34, 0x12, 0x80, 0xE5, 0x7E, 0x40, 0x83, 0x00});
    const FramerOptions opt{LabelOrder::readable, ByteOrder::big};
    check_all_splits("cobs", cat({bytes({0x00}), a}), {{kAlt, 1, 0x123456u}}, opt);
    // 0x657E40C1 has even popcount: delivered, and counted as a parity error
    auto f = framer("cobs");
    const auto got = run(*f, bytes({0x00, 0x09, 0x56, 0x34, 0x12, 0x80, 0xC1, 0x40, 0x7E, 0x65, 0x00}));
    REQUIRE(got.size() == 1);
    CHECK(got[0].word == 0x657E40C1u);
    CHECK(f->counters().parity_errors == 1);
}

TEST_CASE("cobs: encoder writes the hand-stuffed bytes and rejects channel 2") {
    auto f = framer("cobs");
    std::array<std::byte, 10> out{};
    REQUIRE(f->encode({kAlt, 0, 0x100u}, out) == 10);
    CHECK(std::vector<std::byte>(out.begin(), out.end()) ==
          bytes({0x01, 0x02, 0x01, 0x01, 0x05, 0xC1, 0x40, 0x7E, 0xE5, 0x00}));
    CHECK(f->encode({kAlt, 2, 0u}, out) == 0);
    std::array<std::byte, 9> small{};
    CHECK(f->encode({kAlt, 0, 0u}, small) == 0);
}

TEST_CASE("cobs primitive: the Cheshire-Baker examples") {
    const std::array<std::uint8_t, 1> zero{0};
    std::array<std::uint8_t, 8> out{};
    REQUIRE(cobs::encode(zero, out) == 2);
    CHECK(out[0] == 0x01);
    CHECK(out[1] == 0x01);
    const std::array<std::uint8_t, 4> in{0x11, 0x22, 0x00, 0x33};
    REQUIRE(cobs::encode(in, out) == 5);
    CHECK(std::vector<std::uint8_t>(out.begin(), out.begin() + 5) ==
          std::vector<std::uint8_t>{3, 0x11, 0x22, 2, 0x33});
    std::array<std::uint8_t, 4> back{};
    CHECK(cobs::decode(std::span(out).first(5), back) == 4);
    CHECK(back == in);
    const std::array<std::uint8_t, 3> with_zero{2, 0, 1};
    CHECK(cobs::decode(with_zero, back) == 0);
}

TEST_CASE("sync7: documented bit layout, a1 in bit 6 of the sync byte, a32 in bit 3 of the last") {
    // label 001: wire 0x00000080 = a8 only -> byte 1 bit 6. a1+a32: 0x80000001 -> C0 .. 08. a7+a29 -> 81
    // .. 40.
    const auto stream = bytes({0x80, 0x40, 0x00, 0x00, 0x00,  //
                               0xC0, 0x00, 0x00, 0x00, 0x08,  //
                               0x81, 0x00, 0x00, 0x00, 0x40});
    const std::vector<ReceivedWord> expected{
        {0x00000080u, 0, {}}, {0x80000001u, 0, {}}, {0x10000040u, 0, {}}};
    check_all_splits("sync7", stream, expected);
    auto f = framer("sync7");
    run(*f, stream);
    CHECK(f->counters().parity_errors == 2);  // 0x80000001 and 0x10000040 have even popcount
    std::array<std::byte, 5> out{};
    REQUIRE(f->encode({0x80000001u, 0, {}}, out) == 5);
    CHECK(std::vector<std::byte>(out.begin(), out.end()) == bytes({0xC0, 0x00, 0x00, 0x00, 0x08}));
}

TEST_CASE("sync7: resynchronises on the next sync byte; gap drops a partial frame") {
    const auto good = bytes({0x80, 0x40, 0x00, 0x00, 0x00});
    const auto stream = cat({bytes({0x12, 0x34}), good, bytes({0x80, 0x11}), good, bytes({0x55}), good});
    check_all_splits("sync7", stream, std::vector<ReceivedWord>(3, ReceivedWord{0x80u, 0, {}}));
    auto f = framer("sync7");
    run(*f, stream, 1);
    CHECK(f->counters().framing_errors == 1);
    CHECK(f->counters().garbage_bytes == 2 + 2 + 1);
    Collect sink;
    f->feed(bytes({0x80, 0x40, 0x00}), sink);
    f->gap();
    f->feed(bytes({0x00, 0x00}), sink);
    CHECK(sink.words.empty());
    CHECK(f->counters().framing_errors == 2);
}

TEST_CASE("ascii: channel letter glued or spaced, timestamps, CR/LF variants, blank lines") {
    const auto stream = text("E57E40C1\r\nB657E40C1 42\n\r\nC  e57e40c1\t4294967295\rA E57E40C1\n\n");
    const std::vector<ReceivedWord> expected{
        {kAlt, 0, {}}, {0x657E40C1u, 1, 42u}, {kAlt, 2, 4294967295u}, {kAlt, 0, {}}};
    check_all_splits("ascii", stream, expected);
    auto f = framer("ascii");
    run(*f, stream);
    CHECK(f->counters().framing_errors == 0);
    CHECK(f->counters().parity_errors == 1);
}

TEST_CASE("ascii: bad lines are counted and the next line decodes") {
    const std::string runaway(60, '7');
    const auto stream = text("E57E40C\r\nE57E40C1X\nE57E40C1 4294967296\nE57E40C1 1 2\n" + runaway +
                             "\nab E57E40C1\nE57E40C1\n");
    check_all_splits("ascii", stream, {{kAlt, 0, {}}});
    auto f = framer("ascii");
    run(*f, stream, 1);
    CHECK(f->counters().framing_errors == 5);
    CHECK(f->counters().overruns == 1);
    CHECK(f->counters().garbage_bytes == 7 + 9 + 19 + 12 + 60 + 11);
}

TEST_CASE("ascii: encoder") {
    auto f = framer("ascii", {LabelOrder::readable, ByteOrder::little});
    std::array<std::byte, 32> out{};
    const std::size_t n = f->encode({kAlt, 1, 123456u}, out);
    CHECK(std::string(reinterpret_cast<const char*>(out.data()), n) == "B E57E4083 123456\r\n");
    CHECK(f->encode({kAlt, 26, {}}, out) == 0);
}

TEST_CASE("raw: both byte orders, realigned at a gap after garbage") {
    check_all_splits("raw-le", bytes({0xC1, 0x40, 0x7E, 0xE5}), {{kAlt, 0, {}}});
    check_all_splits("raw-be", bytes({0xE5, 0x7E, 0x40, 0xC1}), {{kAlt, 0, {}}});
    auto f = framer("raw-be");
    Collect sink;
    f->feed(bytes({0x99, 0xE5, 0x7E}), sink);  // a stray byte shifts the word
    f->gap();
    f->feed(bytes({0xE5, 0x7E, 0x40, 0xC1}), sink);
    REQUIRE(sink.words.size() == 1);
    CHECK(sink.words[0].word == kAlt);
    CHECK(f->counters().framing_errors == 1);
    CHECK(f->counters().garbage_bytes == 3);
    f->gap();  // idle gap between whole words is no error
    CHECK(f->counters().framing_errors == 1);
    std::array<std::byte, 4> out{};
    REQUIRE(f->encode({kAlt, 0, {}}, out) == 4);
    CHECK(std::vector<std::byte>(out.begin(), out.end()) == bytes({0xE5, 0x7E, 0x40, 0xC1}));
}

TEST_CASE("restart after a reopen: no word is made of bytes from before and after") {
    // The head of one frame, then (the device reopened) the tail of another: together they have the length of
    // a frame, so without restart() they would decode as one word mixed from both.
    for (const char* name : {"cobs", "ascii", "sync7"}) {  // raw has no frame start to find again
        CAPTURE(name);
        auto f = framer(name);
        std::array<std::byte, 32> a{}, b{};
        const std::size_t n = f->encode({kAlt, 0, 1000u}, a);
        REQUIRE(f->encode({0x60000083u, 0, 2000u}, b) == n);
        Collect sink;
        f->feed(std::span(a.data(), n), sink);  // one whole frame first: the framer is in sync
        const std::size_t head = n / 2;
        f->feed(std::span(a.data(), head), sink);
        f->restart();
        f->feed(std::span(b.data() + head, n - head), sink);
        f->feed(std::span(b.data(), n), sink);
        REQUIRE(sink.words.size() == 2);
        CHECK(sink.words[0].word == kAlt);
        CHECK(sink.words[1].word == 0x60000083u);
        CHECK(f->counters().framing_errors == 1);  // the frame the unplug cut short
    }
}

TEST_CASE("factory: names, and an unknown name lists the known ones") {
    for (const auto name : framer_names()) CHECK(framer(name)->name() == name);
    const auto bad = make_framer("slip");
    REQUIRE_FALSE(bad.has_value());
    CHECK(bad.error().find("cobs") != std::string::npos);
    CHECK(parse_label_order("readable") == LabelOrder::readable);
    CHECK_FALSE(parse_label_order("lsb").has_value());
}
