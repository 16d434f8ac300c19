// Logging through spdlog. One logger for the whole program; levels set from the CLI.
#pragma once

#include <spdlog/spdlog.h>

#include <string>

namespace vbc {

// Sets the level from a name: trace, debug, info, warn, error, off. Throws InputError otherwise.
void SetLogLevel(const std::string& level);

// Log lines go to stderr (spdlog's default is stdout), so that a command's output on stdout
// (`--json` summaries, tables) stays what it says it is.
void LogToStderr();

}  // namespace vbc

#define VBC_LOG_DEBUG(...) spdlog::debug(__VA_ARGS__)
#define VBC_LOG_INFO(...) spdlog::info(__VA_ARGS__)
#define VBC_LOG_WARN(...) spdlog::warn(__VA_ARGS__)
#define VBC_LOG_ERROR(...) spdlog::error(__VA_ARGS__)
