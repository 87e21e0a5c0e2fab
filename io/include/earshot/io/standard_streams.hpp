#pragma once
// stdin, stdout and stderr as a program can trust them. A process started with one of
// them closed would hand that descriptor to the next file or socket it opens (Cyclone
// DDS's UDP socket, say) and write its output there; and a write to stdout that fails
// (a full disk, a closed pipe) is silent unless someone asks.

#include <cstdio>
#include <string>

namespace earshot::io {

// Opens /dev/null on every one of descriptors 0, 1 and 2 that is closed, before anything
// else opens a file. Returns the names of those that were closed ("standard output"), to
// warn about; empty when all three were open.
std::string reopen_closed_standard_streams();

// Flushes `stream`; "" when that and every earlier write to it succeeded, else why not
// ("No space left on device", "Broken pipe", or "a write failed" when the reason is gone).
std::string flush_failure(std::FILE* stream);

// Flushes stdout and throws FileError("standard output: ...") naming the error (no space
// left, broken pipe) when that or any earlier write to it failed.
void check_standard_output();

}  // namespace earshot::io
