// Defaults shared by the talus-engine subcommands.
#pragma once

namespace talus::app {

// Where prepared samples are cached when no --cache is given: under the working directory's
// var/, the data directory talusd uses by default too.
inline constexpr const char* kDefaultCacheDir = "var/cache";

}  // namespace talus::app
