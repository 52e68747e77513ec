// Fuzzes the whole configuration path as `hilgate check` takes it: TOML text -> BridgeConfig -> an Engine
// built with open_devices = false -> the model sections. A bad configuration must end in a ConfigError
// (file:line) or a TOML parse error; anything else escaping, or a crash, is a finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "bridge/config/bridge_config.hpp"
#include "bridge/config/config_error.hpp"
#include "bridge/config/model_config.hpp"
#include "bridge/engine/engine.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // Relative paths in the input (DBC files, profiles) resolve beside the shipped examples.
    static const std::string path = HILGATE_SOURCE_DIR "/examples/fuzz-input.toml";
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    try {
        const auto config = hilgate::config::parse_bridge_config(toml::parse(text, std::string_view(path)), path);
        hilgate::engine::RunOptions dry;
        dry.open_devices = false;
        dry.live_status = false;
        const hilgate::engine::Engine engine(config, dry);
        (void)hilgate::config::parse_model_config(config.document, config.path);
    } catch (const hilgate::config::ConfigError&) {
    } catch (const toml::parse_error&) {
    }
    return 0;
}
