// The one way armtune reads an input file (a problem, a URDF, a reference
// CSV, a report, a gains file). Under mpirun the file is read on rank 0 and
// its bytes, or the error reading it raised, are broadcast (common/cluster.h),
// so the other ranks need no file system of their own and every rank parses
// the same text and fails, if it fails, at the same point with the same
// message. In one process it is a plain read.
//
// It sits here, beside the cluster layer, so that no layer above common/
// decides by itself what runs on the root: inputs come through this file,
// batches through cluster::DistributedMap, output through cluster::RootOnly.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace armtune {

// The messages of an InputError for each way a read can fail, each whole.
struct InputFileMessages {
  std::string missing;      // no such file (or its status cannot be read)
  std::string not_regular;  // a folder, a device, a pipe
  std::string too_large;    // over the limit
  std::string unreadable;   // cannot be opened or read
  // "<where>: no such file", ": not a regular file", ": larger than N bytes",
  // ": cannot open file".
  static InputFileMessages For(const std::string& where, std::uintmax_t limit);
};

// The whole file, at most `limit` bytes.
std::string ReadInputFile(const std::filesystem::path& path, std::uintmax_t limit, const InputFileMessages& messages);

// Whether `path` exists, asked on rank 0, the answer on every rank. `why`,
// when given, receives the file system's reason when it could not tell
// (empty otherwise).
bool InputFileExists(const std::filesystem::path& path, std::string* why = nullptr);

// An input that is not one file's bytes (a robot's bag: a folder of
// metadata and a database read through its library): read() runs on rank 0
// only, and the text it returns, or the error it raised, reaches every rank.
std::string ReadInputThrough(const std::function<std::string()>& read);

}  // namespace armtune
