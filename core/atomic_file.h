// Files are written atomically: to a temporary file beside the target, flushed,
// then renamed over it, so a reader never sees a half-written file.
#pragma once

#include <string>
#include <string_view>

namespace assistopt::core {

// Throws std::runtime_error naming the path on any I/O failure. Creates the
// parent directory when missing.
//
// The temporary file is `path.tmp.<host>.<pid>.XXXXXX`. A writer killed before its
// rename leaves one behind; the next write of the same target removes those of this
// host whose process no longer exists (a shared folder's other hosts keep theirs).
void WriteFileAtomically(const std::string& path, std::string_view contents);

// Reads a whole regular file of at most kMaxReadFileBytes; throws std::runtime_error naming the
// path. A directory, a device or a FIFO is refused before anything is read (hostile input: a
// dataset episode linked to /dev/zero was read until memory ran out, a FIFO blocked for ever,
// and a folder read as an empty file made a sweep's base config silently "none").
inline constexpr unsigned long long kMaxReadFileBytes = 1ull << 31;  // 2 GiB
std::string ReadFile(const std::string& path);
// Reads a regular file of at most max_bytes; a directory, a device (/dev/zero), a FIFO or a
// larger file is refused with the path and the reason, before anything is read.
std::string ReadRegularFile(const std::string& path, unsigned long long max_bytes);

}  // namespace assistopt::core
