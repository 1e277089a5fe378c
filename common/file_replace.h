// A file replaced whole: its bytes written to a temporary file beside it (<path>.tmp.<pid>),
// renamed over it, so that a reader sees the old file or the new one, never a part. With
// `durable`, the temporary file is fsynced before the rename and the directory after it: the
// new file survives a crash of the machine once this returns (a Slurm task's answer). Without,
// a crash may leave the old file (a progress file, a cache entry that is checked when read).
#pragma once
#include <string>
#include <string_view>

namespace talus::common {

// False (nothing replaced, the temporary file removed) when any step failed.
bool replace_file(const std::string& path, std::string_view bytes, bool durable);

}  // namespace talus::common
