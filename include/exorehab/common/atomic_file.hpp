// Files written so that an interrupted run never leaves one that looks complete. Part of the
// base module common/, which every module may use: it includes no other module.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>

namespace exorehab::common {

/// Writes `path` atomically: `write` fills a temporary file next to it (same directory), which
/// is renamed to `path` only once written and flushed without error. On any failure (cannot
/// open, `write` throws, stream error, rename fails) the temporary is removed, an existing file
/// at `path` is left untouched, and std::runtime_error (or what `write` threw) propagates.
/// Configuration-time I/O.
void writeFileAtomically(const std::string& path,
                         const std::function<void(std::ostream& out)>& write);

/// Removes the temporaries that writeFileAtomically left in `directory` (not below it) when
/// its process was killed before the rename: files NAME.tmp.PID whose process PID no longer
/// exists. A live process's temporaries are kept (it may still rename them). Returns how many
/// were removed; a missing directory has none. Cost: one pass over the directory.
int removeStaleTemporaries(const std::string& directory);

}  // namespace exorehab::common
