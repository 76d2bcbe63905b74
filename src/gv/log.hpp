// Library log. Messages go to a user-settable sink (stderr by default).
#pragma once

#include <functional>
#include <string>

namespace gv {

enum class LogLevel { Debug, Info, Warning, Error };

using LogSink = std::function<void(LogLevel, const std::string&)>;

// Replaces the sink; an empty function restores the stderr sink.
void setLogSink(LogSink sink);
// Messages below this level are dropped (default Info; GV_LOG=debug lowers it).
void setLogLevel(LogLevel level);

void log(LogLevel level, const std::string& message);
// Whether messages of `level` are kept: for callers that would build a costly message per frame.
bool logEnabled(LogLevel level);
inline void logDebug(const std::string& m) { log(LogLevel::Debug, m); }
inline void logInfo(const std::string& m) { log(LogLevel::Info, m); }
inline void logWarning(const std::string& m) { log(LogLevel::Warning, m); }
inline void logError(const std::string& m) { log(LogLevel::Error, m); }

} // namespace gv
