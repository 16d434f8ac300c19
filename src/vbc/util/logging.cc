#include "vbc/util/logging.h"

#include <spdlog/sinks/stdout_color_sinks.h>

#include "vbc/util/exception.h"

namespace vbc {

void SetLogLevel(const std::string& level) {
  const spdlog::level::level_enum parsed = spdlog::level::from_str(level);
  if (parsed == spdlog::level::off && level != "off") {
    VBC_THROW_INPUT("--log-level: unknown level '{}' (expected trace, debug, info, warn, error, off)",
                    level);
  }
  spdlog::set_level(parsed);
}

void LogToStderr() {
  auto logger = spdlog::stderr_color_mt("vbc");
  logger->set_level(spdlog::default_logger()->level());
  spdlog::set_default_logger(logger);
}

}  // namespace vbc
