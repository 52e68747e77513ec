#include "drivers/arinc429/label_db.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "drivers/toml_value.hpp"

namespace hilgate::a429 {

extern const std::string_view kDefaultLabelsToml;

std::string_view to_string(Encoding e) {
    switch (e) {
        case Encoding::bnr: return "bnr";
        case Encoding::bcd: return "bcd";
        case Encoding::discrete: return "discrete";
    }
    return "?";
}

std::string_view to_string(SsmMeaning m) {
    switch (m) {
        case SsmMeaning::failure_warning: return "failure_warning";
        case SsmMeaning::no_computed_data: return "no_computed_data";
        case SsmMeaning::functional_test: return "functional_test";
        case SsmMeaning::normal: return "normal";
        case SsmMeaning::plus: return "plus";
        case SsmMeaning::minus: return "minus";
    }
    return "?";
}

std::optional<SsmMeaning> parse_ssm_meaning(std::string_view text) {
    for (auto m : {SsmMeaning::failure_warning, SsmMeaning::no_computed_data, SsmMeaning::functional_test,
                   SsmMeaning::normal, SsmMeaning::plus, SsmMeaning::minus})
        if (to_string(m) == text) return m;
    if (text == "ncd") return SsmMeaning::no_computed_data;
    return std::nullopt;
}

SsmTable default_ssm_table(Encoding e) {
    using enum SsmMeaning;
    switch (e) {
        case Encoding::bnr: return {failure_warning, no_computed_data, functional_test, normal};
        case Encoding::bcd: return {plus, no_computed_data, functional_test, minus};
        case Encoding::discrete: return {normal, no_computed_data, functional_test, failure_warning};
    }
    return {};
}

double LabelDef::resolution() const {
    return encoding == Encoding::bnr ? range / std::ldexp(1.0, sig_bits)
                                     : encoding == Encoding::bcd ? bcd_resolution : 1.0;
}

int LabelDef::lsb_bit() const {
    if (encoding == Encoding::bnr) return 29 - sig_bits;
    if (encoding == Encoding::bcd) {
        int width = 0;
        for (int w : digit_bits) width += w;
        return 30 - width;
    }
    return 11;
}

double LabelDef::max_value() const {
    switch (encoding) {
        case Encoding::bnr: return range - resolution();
        case Encoding::bcd: {
            double digits = 0;
            for (std::size_t i = 0; i < digit_bits.size(); ++i)
                digits = digits * 10 + (i == 0 ? std::min(9, (1 << digit_bits[i]) - 1) : 9);
            return digits * bcd_resolution;
        }
        case Encoding::discrete: return (1u << 19) - 1;
    }
    return 0;
}

double LabelDef::min_value() const {
    switch (encoding) {
        case Encoding::bnr: return -range;
        case Encoding::bcd: return -max_value();
        case Encoding::discrete: return 0;
    }
    return 0;
}

std::string DbError::what() const { return source + ":" + std::to_string(line) + ": " + message; }

namespace {

struct Parser {
    std::string_view source;

    [[noreturn]] void fail(const toml::node& node, const std::string& message) const {
        throw DbError{std::string(source), static_cast<int>(node.source().begin.line), message};
    }

    template <class T>
    T required(const toml::table& t, std::string_view key) const {
        const toml::node* node = t.get(key);
        if (!node) fail(t, "label entry needs '" + std::string(key) + "'");
        auto value = toml_value<T>(*node);
        if (!value) fail(*node, "'" + std::string(key) + "' has the wrong type");
        return *value;
    }

    template <class T>
    std::optional<T> optional(const toml::table& t, std::string_view key) const {
        const toml::node* node = t.get(key);
        if (!node) return std::nullopt;
        auto value = toml_value<T>(*node);
        if (!value) fail(*node, "'" + std::string(key) + "' has the wrong type");
        return value;
    }

    LabelDef entry(const toml::table& t) const {
        static constexpr std::string_view kKnown[] = {
            "label", "equipment", "name", "unit", "encoding", "range", "sig_bits", "digits", "resolution",
            "sdi", "ssm", "min_interval_ms", "max_interval_ms", "fields"};
        for (const auto& [key, node] : t) {
            bool known = false;
            for (auto k : kKnown) known |= key.str() == k;
            if (!known) fail(node, "unknown key '" + std::string(key.str()) + "' in a label entry");
        }
        LabelDef def;
        const auto label_text = required<std::string>(t, "label");
        const auto label = parse_label(label_text);
        if (!label) fail(*t.get("label"), "label '" + label_text + "' is not three octal digits (000-377)");
        def.label = *label;
        def.equipment = required<std::string>(t, "equipment");
        def.name = required<std::string>(t, "name");
        def.unit = optional<std::string>(t, "unit").value_or("");
        const auto encoding = required<std::string>(t, "encoding");
        if (encoding == "bnr") def.encoding = Encoding::bnr;
        else if (encoding == "bcd") def.encoding = Encoding::bcd;
        else if (encoding == "discrete") def.encoding = Encoding::discrete;
        else fail(*t.get("encoding"), "encoding '" + encoding + "' is not bnr, bcd or discrete");
        def.ssm = default_ssm_table(def.encoding);
        def.has_sdi = optional<bool>(t, "sdi").value_or(true);
        def.min_interval_ms = optional<double>(t, "min_interval_ms").value_or(0);
        def.max_interval_ms = optional<double>(t, "max_interval_ms").value_or(0);
        if (def.encoding == Encoding::bnr) bnr(t, def);
        if (def.encoding == Encoding::bcd) bcd(t, def);
        if (def.encoding == Encoding::discrete) discrete(t, def);
        if (const toml::node* ssm = t.get("ssm")) ssm_table(*ssm, def);
        if (def.lsb_bit() < (def.has_sdi ? 11 : 9))
            fail(t, "data reach below bit " + std::to_string(def.has_sdi ? 11 : 9) +
                        (def.has_sdi ? " (set sdi = false for words with data in bits 9-10)" : ""));
        return def;
    }

    void bnr(const toml::table& t, LabelDef& def) const {
        def.range = required<double>(t, "range");
        def.sig_bits = static_cast<int>(required<std::int64_t>(t, "sig_bits"));
        if (!(def.range > 0)) fail(*t.get("range"), "range must be positive");
        if (def.sig_bits < 1 || def.sig_bits > 20) fail(*t.get("sig_bits"), "sig_bits must be 1..20");
    }

    void bcd(const toml::table& t, LabelDef& def) const {
        const toml::array* digits = t.get_as<toml::array>("digits");
        if (!digits || digits->empty()) fail(t, "a bcd label needs digits = [widths, most significant first]");
        for (const auto& d : *digits) {
            auto width = toml_value<std::int64_t>(d);
            if (!width || *width < 1 || *width > 4) fail(d, "BCD digit widths are 1..4 bits");
            def.digit_bits.push_back(static_cast<int>(*width));
        }
        def.bcd_resolution = required<double>(t, "resolution");
        if (!(def.bcd_resolution > 0)) fail(*t.get("resolution"), "resolution must be positive");
    }

    void discrete(const toml::table& t, LabelDef& def) const {
        const toml::array* fields = t.get_as<toml::array>("fields");
        if (!fields) return;
        for (const auto& f : *fields) {
            const toml::table* ft = f.as_table();
            if (!ft) fail(f, "a field is { name = \"...\", bits = [lsb, msb] }");
            DiscreteField field;
            field.name = required<std::string>(*ft, "name");
            const toml::array* bits = ft->get_as<toml::array>("bits");
            if (!bits || bits->size() != 2) fail(f, "field bits = [lsb, msb]");
            const auto lsb = toml_value<std::int64_t>((*bits)[0]), msb = toml_value<std::int64_t>((*bits)[1]);
            if (!lsb || !msb) fail(f, "field bits = [lsb, msb], two bit numbers");
            field.lsb_bit = static_cast<int>(*lsb);
            field.msb_bit = static_cast<int>(*msb);
            if (field.lsb_bit < (def.has_sdi ? 11 : 9) || field.msb_bit > 29 || field.lsb_bit > field.msb_bit)
                fail(f, "field bits must lie within 11..29 (9..29 without SDI), lsb <= msb");
            def.fields.push_back(std::move(field));
        }
    }

    void ssm_table(const toml::node& node, LabelDef& def) const {
        const toml::array* codes = node.as_array();
        if (!codes || codes->size() != 4) fail(node, "ssm = [meaning of 00, 01, 10, 11]");
        for (std::size_t i = 0; i < 4; ++i) {
            auto text = (*codes)[i].value<std::string>();
            auto meaning = text ? parse_ssm_meaning(*text) : std::nullopt;
            if (!meaning)
                fail((*codes)[i], "SSM meaning is one of failure_warning, no_computed_data, functional_test, "
                                  "normal, plus, minus");
            def.ssm[i] = *meaning;
        }
    }
};

}  // namespace

tl::expected<LabelDb, DbError> LabelDb::parse(std::string_view toml_text, std::string_view source) {
    const Parser parser{source};
    try {
        toml::table doc = toml::parse(toml_text, source);
        for (const auto& [key, node] : doc)
            if (key.str() != "label") parser.fail(node, "unknown top-level key '" + std::string(key.str()) + "'");
        LabelDb db;
        if (const toml::array* labels = doc.get_as<toml::array>("label")) {
            for (const auto& node : *labels) {
                const toml::table* t = node.as_table();
                if (!t) parser.fail(node, "use [[label]] tables");
                if (auto added = db.add(parser.entry(*t)); !added) parser.fail(*t, added.error());
            }
        }
        return db;
    } catch (const toml::parse_error& e) {
        return tl::unexpected(
            DbError{std::string(source), static_cast<int>(e.source().begin.line), std::string(e.description())});
    } catch (const DbError& e) {
        return tl::unexpected(e);
    }
}

tl::expected<LabelDb, DbError> LabelDb::load(const std::string& path) {
    std::ifstream in(path);
    if (!in) return tl::unexpected(DbError{path, 0, "cannot open the label file"});
    std::stringstream text;
    text << in.rdbuf();
    return parse(text.str(), path);
}

const LabelDb& LabelDb::builtin() {
    static const LabelDb db = [] {
        auto parsed = parse(kDefaultLabelsToml, "<built-in labels.toml>");
        if (!parsed) throw std::logic_error(parsed.error().what());
        return std::move(*parsed);
    }();
    return db;
}

tl::expected<void, std::string> LabelDb::add(LabelDef def) {
    for (const auto& e : entries_) {
        if (e.label == def.label && e.equipment == def.equipment)
            return tl::unexpected("label " + format_label(def.label) + " is defined twice for equipment '" +
                                  def.equipment + "'");
    }
    entries_.push_back(std::move(def));
    return {};
}

const LabelDef* LabelDb::find(std::uint8_t label, std::string_view equipment) const {
    for (const auto& e : entries_)
        if (e.label == label && (equipment.empty() || e.equipment == equipment)) return &e;
    return nullptr;
}

const LabelDef* LabelDb::find(std::string_view name, std::string_view equipment) const {
    for (const auto& e : entries_)
        if (e.name == name && (equipment.empty() || e.equipment == equipment)) return &e;
    return nullptr;
}

std::vector<std::string> LabelDb::equipment() const {
    std::vector<std::string> out;
    for (const auto& e : entries_)
        if (std::find(out.begin(), out.end(), e.equipment) == out.end()) out.push_back(e.equipment);
    return out;
}

LabelDb::View LabelDb::view(std::string_view equipment) const {
    View v{};
    for (const auto& e : entries_)
        if ((equipment.empty() || e.equipment == equipment) && !v[e.label]) v[e.label] = &e;
    return v;
}

}  // namespace hilgate::a429
