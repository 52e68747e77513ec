#include <doctest/doctest.h>

#include <cmath>

#include "drivers/arinc429/codec.hpp"

using namespace hilgate::a429;

namespace {
struct Row {
    const char* label;
    const char* equipment;
    double range;
    int sig_bits;
    bool sdi;
};
// The issue's required rows (range / sig bits from ARINC 429 Part 1 as quoted in reference/arinc429.md).
constexpr Row kRequired[] = {
    {"076", "gnss", 131072, 20, false}, {"100", "fcc", 180, 12, true},    {"101", "fcc", 180, 12, true},
    {"102", "fcc", 65536, 16, true},    {"103", "fcc", 512, 11, true},    {"104", "fcc", 16384, 10, true},
    {"106", "fcc", 4096, 12, true},     {"110", "gnss", 180, 20, false},  {"111", "gnss", 180, 20, false},
    {"112", "gnss", 4096, 15, true},    {"114", "fmc", 180, 12, true},    {"116", "fmc", 128, 15, true},
    {"117", "fmc", 2048, 11, true},     {"140", "fcc", 180, 12, true},    {"141", "fcc", 180, 12, true},
    {"142", "fcc", 32, 12, true},       {"164", "ra", 8192, 16, true},    {"173", "ils", 0.4, 12, true},
    {"174", "ils", 0.8, 12, true},      {"202", "dme", 512, 16, true},    {"203", "adc", 131072, 17, true},
    {"204", "adc", 131072, 17, true},   {"205", "adc", 4.096, 16, true},  {"206", "adc", 1024, 14, true},
    {"210", "adc", 2048, 15, true},     {"211", "adc", 512, 11, true},    {"212", "adc", 32768, 11, true},
    {"213", "adc", 512, 11, true},      {"222", "vor", 180, 12, true},    {"310", "irs", 180, 20, false},
    {"311", "irs", 180, 20, false},     {"312", "irs", 4096, 15, true},   {"313", "irs", 180, 15, true},
    {"314", "irs", 180, 15, true},      {"320", "irs", 180, 15, true},    {"321", "irs", 180, 15, true},
    {"323", "irs", 4, 12, true},        {"324", "irs", 180, 14, true},    {"325", "irs", 180, 14, true},
    {"326", "irs", 128, 15, true},      {"327", "irs", 128, 15, true},    {"330", "irs", 128, 15, true},
    {"331", "irs", 4, 15, true},        {"332", "irs", 4, 15, true},      {"333", "irs", 4, 15, true},
    {"361", "irs", 131072, 20, false},  {"365", "irs", 32768, 15, true},  {"366", "irs", 4096, 15, true},
    {"367", "irs", 4096, 15, true},
};

Word data_field(Word w) { return (w >> 10) & 0x7FFFFu; }
}  // namespace

TEST_CASE("every required BNR row: resolution = range / 2^sig_bits, field from bit 28 down") {
    const auto& db = LabelDb::builtin();
    for (const auto& row : kRequired) {
        CAPTURE(row.label);
        const LabelDef* def = db.find(*parse_label(row.label), row.equipment);
        REQUIRE(def != nullptr);
        CHECK(def->encoding == Encoding::bnr);
        CHECK(def->range == row.range);
        CHECK(def->sig_bits == row.sig_bits);
        CHECK(def->has_sdi == row.sdi);
        const double lsb = row.range / std::pow(2.0, row.sig_bits);
        CHECK(def->resolution() == doctest::Approx(lsb).epsilon(1e-15));
        // One LSB sets exactly ARINC bit 29 - sig_bits; -range sets the sign bit 29 and nothing below.
        const Word one = *encode(*def, lsb);
        CHECK(((one >> (29 - row.sig_bits - 1)) & 1u) == 1u);
        CHECK((one & ((1u << (29 - row.sig_bits - 1)) - 1u) & ~0xFFu & ~0x300u) == 0u);
        const Word most_negative = *encode(*def, -row.range);
        CHECK(bit(most_negative, 29));
        CHECK(decode_value(most_negative, *def) == doctest::Approx(-row.range));
        // The largest encodable value is range - LSB; one LSB more is an error, not a wrap.
        CHECK(decode_value(*encode(*def, row.range - lsb), *def) == doctest::Approx(row.range - lsb));
        CHECK(encode(*def, row.range).error() == EncodeError::out_of_range);
        CHECK(encode(*def, -row.range - lsb).error() == EncodeError::out_of_range);
        CHECK(def->max_interval_ms > def->min_interval_ms);
    }
}

TEST_CASE("contract example: 0x657E40C1 is pressure altitude 45000 ft, SSM normal, bad parity") {
    const auto& db = LabelDb::builtin();
    const auto view = db.view();
    const Decoded d = decode(0x657E40C1u, view[0203]);
    REQUIRE(d.def != nullptr);
    CHECK(d.def->name == "pressure_altitude");
    CHECK(d.def->unit == "ft");
    CHECK(d.sdi == 0u);
    CHECK(d.ssm == 3);
    CHECK(d.ssm_meaning == SsmMeaning::normal);
    CHECK_FALSE(d.parity_ok);
    CHECK(d.value == 45000.0);
    // Encoding 45000 ft with SSM normal gives the same word with the parity bit set.
    CHECK(*encode(*d.def, 45000.0, 0, 3) == 0xE57E40C1u);
}

TEST_CASE("BNR rounds to the nearest LSB and keeps the sign in two's complement") {
    const LabelDef& def = *LabelDb::builtin().find(0206, "adc");  // CAS, 0.0625 kt
    CHECK(decode_value(*encode(def, 250.03), def) == 250.0);
    CHECK(decode_value(*encode(def, 250.04), def) == 250.0625);
    CHECK(decode_value(*encode(def, -3.0), def) == -3.0);
    const Word w = *encode(def, -0.0625);
    CHECK(bit(w, 29));
    CHECK((data_field(w) >> (15 - 11)) == (0x7FFFFu >> (15 - 11)));  // all ones from bit 15 to 29
}

TEST_CASE("20-bit BNR words carry data in bits 9-10 and have no SDI") {
    const auto& db = LabelDb::builtin();
    const LabelDef& lat = *db.find(0310, "irs");
    const double lsb = 180.0 / (1 << 20);
    const Word w = *encode(lat, lsb);
    CHECK(bit(w, 9));
    CHECK(decode(w, &lat).sdi == std::nullopt);
    CHECK(decode_value(*encode(lat, 50.123456), lat) == doctest::Approx(50.123456).epsilon(lsb));
    CHECK(encode(lat, 1.0, 1).error() == EncodeError::bad_sdi);
}

TEST_CASE("BCD: DME 201 is 3-bit hundreds then four 4-bit digits, 0.01 NM") {
    const LabelDef& dme = *LabelDb::builtin().find(0201, "dme");
    // 123.45 NM: hundreds=1 (bits 29-27), tens=2 (26-23), units=3 (22-19), tenths=4 (18-15), hundredths=5 (14-11)
    const Word w = *encode(dme, 123.45);
    const Word expected_data = (1u << 16) | (2u << 12) | (3u << 8) | (4u << 4) | 5u;
    CHECK(data_field(w) == expected_data);
    CHECK(ssm_of(w) == 0);  // plus
    CHECK(*decode_value(w, dme) == doctest::Approx(123.45));
    CHECK(dme.max_value() == doctest::Approx(799.99));
    CHECK(encode(dme, 800.0).error() == EncodeError::out_of_range);
    // A digit above 9 is not valid BCD: no value.
    CHECK_FALSE(decode_value(make_word(0201, 0, 0xA, 0), dme).has_value());
}

TEST_CASE("BCD sign is in the SSM: 11 = minus") {
    const LabelDef& rh = *LabelDb::builtin().find(0165, "ra");
    const Word w = *encode(rh, -12.3);
    CHECK(ssm_of(w) == 3);
    CHECK(*decode_value(w, rh) == doctest::Approx(-12.3));
    CHECK(decode(w, &rh).ssm_meaning == SsmMeaning::minus);
    CHECK(encode(rh, -12.3, 0, 0).error() == EncodeError::bad_ssm);
    CHECK(decode(*encode(rh, 12.3, 0, 1), &rh).ssm_meaning == SsmMeaning::no_computed_data);
}

TEST_CASE("the same label means different things per equipment") {
    const auto& db = LabelDb::builtin();
    CHECK(db.find(0165)->equipment == "ra");  // first in file is the default
    CHECK(db.find(0165, "ra")->encoding == Encoding::bcd);
    CHECK(db.find(0165, "gnss")->encoding == Encoding::bnr);
    CHECK(db.view("gnss")[0165]->name == "gnss_vertical_velocity");
    CHECK(db.view("adc")[0165] == nullptr);
}

TEST_CASE("SSM tables per encoding, overridable per label") {
    using enum SsmMeaning;
    CHECK(default_ssm_table(Encoding::bnr) == SsmTable{failure_warning, no_computed_data, functional_test, normal});
    CHECK(default_ssm_table(Encoding::bcd) == SsmTable{plus, no_computed_data, functional_test, minus});
    CHECK(default_ssm_table(Encoding::discrete) ==
          SsmTable{normal, no_computed_data, functional_test, failure_warning});
    const auto db = LabelDb::parse(R"(
[[label]]
label = "077"
equipment = "pws"
name = "odd_vendor_word"
encoding = "bnr"
range = 100
sig_bits = 10
ssm = ["normal", "no_computed_data", "functional_test", "failure_warning"]
)",
                                   "test.toml");
    REQUIRE(db.has_value());
    const LabelDef& def = *db->find(077);
    CHECK(decode(*encode(def, 1.0, 0, 0), &def).ssm_meaning == normal);
    CHECK(decode(*encode(def, 1.0, 0, 3), &def).ssm_meaning == failure_warning);
}

TEST_CASE("discrete words: named bit fields, value is bits 11-29") {
    const auto db = LabelDb::parse(R"(
[[label]]
label = "270"
equipment = "adc"
name = "adc_discretes"
encoding = "discrete"
fields = [ { name = "valid", bits = [11, 11] }, { name = "mode", bits = [12, 14] } ]
)",
                                   "test.toml");
    REQUIRE(db.has_value());
    const LabelDef& def = *db->find(0270);
    REQUIRE(def.fields.size() == 2);
    const Word w = *encode(def, 0b1011);  // valid=1, mode=0b101
    CHECK(bit(w, 11));
    CHECK(((w >> 11) & 0x7u) == 0b101u);
    CHECK(decode_value(w, def) == 11.0);
    CHECK(decode(w, &def).ssm_meaning == SsmMeaning::normal);
    CHECK(encode(def, 0.5).error() == EncodeError::not_representable);
    CHECK(encode(def, -1).error() == EncodeError::not_representable);
}

TEST_CASE("label files: errors carry file:line") {
    auto bad_key = LabelDb::parse("[[label]]\nlabel = \"203\"\nequipment = \"adc\"\nname = \"x\"\n"
                                  "encoding = \"bnr\"\nrange = 1\nsig_bits = 4\ncolour = \"red\"\n",
                                  "labels.toml");
    REQUIRE_FALSE(bad_key.has_value());
    CHECK(bad_key.error().what() == "labels.toml:8: unknown key 'colour' in a label entry");

    auto bad_label = LabelDb::parse("[[label]]\nlabel = \"208\"\nequipment = \"adc\"\nname = \"x\"\n", "f.toml");
    REQUIRE_FALSE(bad_label.has_value());
    CHECK(bad_label.error().line == 2);

    auto missing = LabelDb::parse("[[label]]\nlabel = \"203\"\nname = \"x\"\n", "f.toml");
    REQUIRE_FALSE(missing.has_value());
    CHECK(missing.error().message.find("equipment") != std::string::npos);

    auto syntax = LabelDb::parse("[[label]\n", "f.toml");
    REQUIRE_FALSE(syntax.has_value());
    CHECK(syntax.error().line == 1);

    auto twice = LabelDb::parse("[[label]]\nlabel=\"203\"\nequipment=\"a\"\nname=\"x\"\nencoding=\"bnr\"\n"
                                "range=1\nsig_bits=4\n[[label]]\nlabel=\"203\"\nequipment=\"a\"\nname=\"y\"\n"
                                "encoding=\"bnr\"\nrange=1\nsig_bits=4\n",
                                "f.toml");
    REQUIRE_FALSE(twice.has_value());
    CHECK(twice.error().line == 8);

    auto wide = LabelDb::parse("[[label]]\nlabel=\"310\"\nequipment=\"a\"\nname=\"x\"\nencoding=\"bnr\"\n"
                               "range=180\nsig_bits=20\n",
                               "f.toml");
    REQUIRE_FALSE(wide.has_value());  // 20 bits reach bit 9: needs sdi = false
    CHECK(wide.error().message.find("sdi = false") != std::string::npos);

    // A float where a whole number goes is refused at its line, however large (toml++'s own conversion of
    // 1e111 to an integer is undefined: the fuzzer found it).
    auto huge_bits = LabelDb::parse("[[label]]\nlabel=\"270\"\nequipment=\"a\"\nname=\"d\"\nencoding=\"discrete\"\n"
                                    "fields = [ { name = \"v\", bits = [1.1e111, 11] } ]\n",
                                    "f.toml");
    REQUIRE_FALSE(huge_bits.has_value());
    CHECK(huge_bits.error().what() == "f.toml:6: field bits = [lsb, msb], two bit numbers");
    auto float_width = LabelDb::parse("[[label]]\nlabel=\"203\"\nequipment=\"a\"\nname=\"x\"\nencoding=\"bnr\"\n"
                                      "range=1\nsig_bits=1e111\n",
                                      "f.toml");
    REQUIRE_FALSE(float_width.has_value());
    CHECK(float_width.error().what() == "f.toml:7: 'sig_bits' has the wrong type");
}

TEST_CASE("round trips over random values for every BNR label") {
    std::uint64_t state = 0x9E3779B97F4A7C15u;
    auto next = [&state] {
        state ^= state << 13, state ^= state >> 7, state ^= state << 17;
        return static_cast<double>(state >> 11) / 9007199254740992.0;  // [0, 1)
    };
    for (const auto& def : LabelDb::builtin().entries()) {
        if (def.encoding != Encoding::bnr) continue;
        CAPTURE(def.name);
        for (int i = 0; i < 200; ++i) {
            const double value = def.min_value() + next() * (def.max_value() - def.min_value());
            const auto word = encode(def, value, def.has_sdi ? static_cast<unsigned>(i % 4) : 0u);
            REQUIRE(word.has_value());
            CHECK(parity_ok(*word));
            CHECK(label_of(*word) == def.label);
            CHECK(std::fabs(*decode_value(*word, def) - value) <= def.resolution() / 2 * (1 + 1e-9));
        }
    }
}
