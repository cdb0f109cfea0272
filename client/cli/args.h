// A small command-line flag parser for the dpnav subcommands: `--name value`,
// `--name=value` and value-less switches, each subcommand declaring the flags
// it knows (unknown flags and stray arguments are errors, not ignored).
// Plain values: thread-compatible.
#ifndef DPNAV_CLIENT_CLI_ARGS_H_
#define DPNAV_CLIENT_CLI_ARGS_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace dpnav::cli {

struct FlagSpec {
  std::string name;        // Without the leading "--".
  std::string value_name;  // E.g. "FILE"; empty for a switch without a value.
  std::string help;        // One line.
  bool repeated = false;   // May be given more than once (GetAll).
  bool takes_value() const { return !value_name.empty(); }
};

class ParsedFlags {
 public:
  // Parses argv[first..argc). `--help` / `-h` set help_requested().
  static absl::StatusOr<ParsedFlags> Parse(int argc, char** argv, int first,
                                           const std::vector<FlagSpec>& specs);

  bool help_requested() const { return help_; }
  bool Has(absl::string_view name) const;
  // The flag's value, or nullopt when absent.
  std::optional<std::string> Get(absl::string_view name) const;
  // Typed values; INVALID_ARGUMENT names the flag when the text is malformed.
  absl::StatusOr<std::string> GetRequired(absl::string_view name) const;
  absl::StatusOr<double> GetDouble(absl::string_view name, double default_value) const;
  absl::StatusOr<int64_t> GetInt(absl::string_view name, int64_t default_value) const;
  // Every value of a repeated flag, in order (empty when absent).
  std::vector<std::string> GetAll(absl::string_view name) const;

 private:
  std::map<std::string, std::string, std::less<>> values_;
  std::map<std::string, std::vector<std::string>, std::less<>> all_values_;
  bool help_ = false;
};

// "  --name VALUE  help" lines for a usage message.
std::string FlagHelp(const std::vector<FlagSpec>& specs);

}  // namespace dpnav::cli

#endif  // DPNAV_CLIENT_CLI_ARGS_H_
