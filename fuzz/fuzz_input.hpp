// What every fuzz target over outside input checks: the reader either accepts the input or
// rejects it with an exception of the type it documents (std::invalid_argument, or
// std::runtime_error for an I/O-level failure) carrying a message. Any other exception type, an
// empty message, a crash or undefined behaviour (the sanitizers) is a finding and aborts, so
// that libFuzzer records the input.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeinfo>

namespace exorehab::fuzz {

/// The fuzzer's bytes as text (YAML, JSON, key=value and CSV readers all take text).
inline std::string textOf(const std::uint8_t* bytes, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(bytes), size);
}

/// Aborts with `why` and the input, so that the crash file and the log both say what broke.
[[noreturn]] inline void finding(std::string_view why, std::string_view input) {
  std::fprintf(stderr, "fuzz finding: %.*s\n  input (%zu bytes): %.*s\n",
               static_cast<int>(why.size()), why.data(), input.size(),
               static_cast<int>(input.size()), input.data());
  std::abort();
}

/// Runs `read`; accepts a return or a documented rejection, aborts on anything else.
template <class Read>
void expectAcceptOrReject(std::string_view input, Read&& read) {
  try {
    read();
  } catch (const std::invalid_argument& e) {
    if (std::string_view(e.what()).empty()) finding("invalid_argument without a message", input);
  } catch (const std::runtime_error& e) {
    if (std::string_view(e.what()).empty()) finding("runtime_error without a message", input);
    // YAML-cpp and nlohmann-json errors derive from std::runtime_error / std::exception: a
    // reader must wrap them into its own message, so their own types are findings.
    const std::string type = typeid(e).name();
    if (type != typeid(std::runtime_error).name()) {
      finding("unexpected exception type " + type + ": " + e.what(), input);
    }
  } catch (const std::exception& e) {
    finding(std::string("unexpected exception type ") + typeid(e).name() + ": " + e.what(), input);
  } catch (...) {
    finding("exception that is not a std::exception", input);
  }
}

/// What a writer owes its reader: `yaml`, written from an accepted input, is accepted again and
/// written back unchanged by `reread` (parse, then write). Called inside expectAcceptOrReject's
/// `read`, where a rejection would pass as the input's own: here it is a finding.
template <class Reread>
void expectReadsBack(std::string_view input, const std::string& yaml, Reread&& reread) {
  std::string again;
  try {
    again = reread(yaml);
  } catch (const std::exception& e) {
    finding(std::string("accepted input's own YAML is rejected: ") + e.what(), input);
  }
  if (again != yaml) finding("accepted input does not read back from its YAML", input);
}

}  // namespace exorehab::fuzz
