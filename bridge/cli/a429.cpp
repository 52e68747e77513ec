// `hilgate a429 decode|encode|labels`: the ARINC-429 word codec on the command line (contract in DESIGN.md).
#include <CLI/CLI.hpp>
#include <charconv>
#include <fmt/format.h>
#include <iostream>
#include <nlohmann/json.hpp>

#include "bridge/cli/command.hpp"
#include "drivers/arinc429/codec.hpp"

namespace hilgate::cli {

std::string a429_manual();

namespace {

struct LabelOptions {
    std::string labels_file;
    std::string order = "wire";
    std::string equipment;

    void add_to(CLI::App& app) {
        app.add_option("--labels", labels_file, "label database (TOML); default: the built-in one");
        app.add_option("--label-order", order, "wire (bit 0 = ARINC bit 1) or readable (low byte reads as label)");
        app.add_option("--equipment", equipment, "equipment whose label definitions apply (default: first in file)");
    }
    a429::LabelOrder label_order() const {
        if (order == "wire") return a429::LabelOrder::wire;
        if (order == "readable") return a429::LabelOrder::readable;
        throw UsageError("--label-order must be wire or readable, not '" + order + "'");
    }
    a429::LabelDb load() const {
        if (labels_file.empty()) return a429::LabelDb::builtin();
        auto db = a429::LabelDb::load(labels_file);
        if (!db) throw UsageError(db.error().what());
        return std::move(*db);
    }
};

nlohmann::ordered_json word_json(const a429::Decoded& d) {
    nlohmann::ordered_json j;
    j["word"] = a429::format_word(d.word);
    j["label"] = a429::format_label(d.label);
    j["sdi"] = d.sdi ? nlohmann::ordered_json(*d.sdi) : nlohmann::ordered_json(nullptr);
    j["ssm"] = d.ssm;
    j["ssm_meaning"] = d.ssm_meaning ? nlohmann::ordered_json(a429::to_string(*d.ssm_meaning))
                                     : nlohmann::ordered_json(nullptr);
    j["parity_ok"] = d.parity_ok;
    j["name"] = d.def ? nlohmann::ordered_json(d.def->name) : nlohmann::ordered_json(nullptr);
    j["unit"] = d.def ? nlohmann::ordered_json(d.def->unit) : nlohmann::ordered_json(nullptr);
    if (!d.value) {
        j["value"] = nullptr;
    } else if (*d.value == std::floor(*d.value) && std::fabs(*d.value) < 9.0e15) {
        j["value"] = static_cast<std::int64_t>(*d.value);  // 45000, not 45000.0
    } else {
        j["value"] = *d.value;
    }
    if (d.def && d.def->encoding == a429::Encoding::bcd && !d.value) j["error"] = "BCD digit above 9";
    if (d.def && !d.def->fields.empty()) {
        nlohmann::ordered_json fields;
        for (const auto& f : d.def->fields)
            fields[f.name] = (d.word >> (f.lsb_bit - 1)) & ((1u << (f.msb_bit - f.lsb_bit + 1)) - 1u);
        j["fields"] = fields;
    }
    return j;
}

int decode(int argc, char** argv) {
    CLI::App app{"decode ARINC-429 words", "hilgate a429 decode"};
    LabelOptions options;
    options.add_to(app);
    std::vector<std::string> words;
    app.add_option("WORD", words, "32-bit words in hex (0x657E40C1)")->required();
    if (!parse(app, argc, argv, a429_manual())) return 0;
    const auto order = options.label_order();
    const auto db = options.load();
    if (!options.equipment.empty() && db.view(options.equipment) == a429::LabelDb::View{})
        throw UsageError("no labels for equipment '" + options.equipment + "'");
    const auto view = db.view(options.equipment);
    for (const auto& text : words) {
        const auto parsed = a429::parse_word(text);
        if (!parsed) throw UsageError("'" + text + "' is not a 32-bit hex word");
        const a429::Word wire = a429::convert_order(*parsed, order, a429::LabelOrder::wire);
        auto decoded = a429::decode(wire, view[a429::label_of(wire)]);
        decoded.word = *parsed;  // report the word as given
        std::cout << word_json(decoded).dump() << '\n';
    }
    return 0;
}

int encode(int argc, char** argv) {
    CLI::App app{"encode an ARINC-429 word", "hilgate a429 encode"};
    LabelOptions options;
    options.add_to(app);
    std::string label_text, value_text;
    unsigned sdi = 0;
    std::optional<unsigned> ssm;
    app.add_option("LABEL", label_text, "octal label (203)")->required();
    app.add_option("VALUE", value_text, "value in the label's unit")->required();
    app.add_option("--sdi", sdi, "source/destination identifier 0..3");
    app.add_option("--ssm", ssm, "sign/status matrix 0..3 (default: normal, or the BCD sign)");
    if (!parse(app, argc, argv, a429_manual())) return 0;
    const auto order = options.label_order();
    const auto label = a429::parse_label(label_text);
    if (!label) throw UsageError("label '" + label_text + "' is not three octal digits (000-377)");
    double value = 0;
    const auto [end, ec] = std::from_chars(value_text.data(), value_text.data() + value_text.size(), value);
    if (ec != std::errc{} || end != value_text.data() + value_text.size())
        throw UsageError("'" + value_text + "' is not a number");
    const auto db = options.load();
    const a429::LabelDef* def = db.find(*label, options.equipment);
    if (!def) throw UsageError("label " + label_text + " is not in the label database" +
                               (options.equipment.empty() ? "" : " for equipment '" + options.equipment + "'"));
    const auto word = a429::encode(*def, value, sdi, ssm);
    if (!word) {
        std::string why(a429::to_string(word.error()));
        if (word.error() == a429::EncodeError::out_of_range)
            why += fmt::format(" [{}, {}] {}", def->min_value(), def->max_value(), def->unit);
        throw UsageError(def->name + " = " + value_text + ": " + why);
    }
    std::cout << a429::format_word(a429::convert_order(*word, a429::LabelOrder::wire, order)) << '\n';
    return 0;
}

int labels(int argc, char** argv) {
    CLI::App app{"list the label database", "hilgate a429 labels"};
    LabelOptions options;
    options.add_to(app);
    if (!parse(app, argc, argv, a429_manual())) return 0;
    const auto db = options.load();
    for (const auto& e : db.entries()) {
        if (!options.equipment.empty() && e.equipment != options.equipment) continue;
        nlohmann::ordered_json j;
        j["label"] = a429::format_label(e.label);
        j["equipment"] = e.equipment;
        j["name"] = e.name;
        j["unit"] = e.unit;
        j["encoding"] = a429::to_string(e.encoding);
        j["resolution"] = e.resolution();
        j["min"] = e.min_value();
        j["max"] = e.max_value();
        j["sdi"] = e.has_sdi;
        j["min_interval_ms"] = e.min_interval_ms;
        j["max_interval_ms"] = e.max_interval_ms;
        std::cout << j.dump() << '\n';
    }
    return 0;
}

}  // namespace

std::string a429_manual() {
    return R"(hilgate a429 - ARINC-429 words through the label database

SYNOPSIS
  hilgate a429 decode [--labels FILE] [--label-order wire|readable] [--equipment EQ] WORD...
  hilgate a429 encode LABEL VALUE [--sdi N] [--ssm N] [--labels FILE] [--label-order ...] [--equipment EQ]
  hilgate a429 labels [--labels FILE] [--equipment EQ]

DESCRIPTION
  decode prints one JSON object per word:
    {"word":"0x657E40C1","label":"203","sdi":0,"ssm":3,"ssm_meaning":"normal","parity_ok":false,
     "name":"pressure_altitude","unit":"ft","value":45000}
  label is the octal label as people write it. A word with bad parity is still decoded ("parity_ok":false).
  An unknown label gives "name":null,"value":null; labels whose data use bits 9-10 give "sdi":null.
  encode prints the word as 0xXXXXXXXX with odd parity; a value outside the label's range is an error,
  never a wrap. BNR values round to the nearest LSB (resolution = range / 2^sig_bits).
  labels lists the database, one JSON object per definition.

  Label order: wire (default) means the integer's bit 0 is ARINC bit 1, so the label's MSB is bit 0 - the
  ARINC 429 Part 1 convention (0x...C1 carries label 203). readable means the low byte already reads as the
  label (0x83 for 203), as many interface cards present it.
  Equipment: a label's meaning depends on its source (165 is BCD radio height from a radio altimeter, BNR
  vertical velocity from GNSS). Without --equipment the first definition in the database applies.

EXAMPLES
  hilgate a429 decode 0x657E40C1
  hilgate a429 encode 203 45000 --ssm 3
  hilgate a429 encode 165 -12.5 --equipment gnss
  hilgate a429 decode --label-order readable 0x657E4083

EXIT STATUS
  0 success; 2 bad input (not hex, more than 32 bits, bad octal label, value out of range, unknown label
  for encode) with one line on stderr.
)";
}

int run_a429(int argc, char** argv) {
    if (argc < 2) throw UsageError("usage: hilgate a429 decode|encode|labels ... (see `hilgate help a429`)");
    const std::string_view verb = argv[1];
    if (verb == "decode") return decode(argc - 1, argv + 1);
    if (verb == "encode") return encode(argc - 1, argv + 1);
    if (verb == "labels") return labels(argc - 1, argv + 1);
    if (verb == "--help" || verb == "-h") {
        std::cout << a429_manual();
        return 0;
    }
    throw UsageError("unknown a429 verb '" + std::string(verb) + "' (decode, encode, labels)");
}

}  // namespace hilgate::cli
