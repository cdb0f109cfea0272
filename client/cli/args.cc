#include "client/cli/args.h"

#include <cmath>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace dpnav::cli {

absl::StatusOr<ParsedFlags> ParsedFlags::Parse(int argc, char** argv, int first,
                                               const std::vector<FlagSpec>& specs) {
  ParsedFlags out;
  for (int k = first; k < argc; ++k) {
    absl::string_view arg = argv[k];
    if (arg == "--help" || arg == "-h") {
      out.help_ = true;
      continue;
    }
    if (!absl::StartsWith(arg, "--") || arg.size() == 2) {
      return absl::InvalidArgumentError(absl::StrCat("unexpected argument '", arg, "'"));
    }
    arg.remove_prefix(2);
    std::optional<std::string> inline_value;
    if (const size_t eq = arg.find('='); eq != absl::string_view::npos) {
      inline_value = std::string(arg.substr(eq + 1));
      arg = arg.substr(0, eq);
    }
    const FlagSpec* spec = nullptr;
    for (const FlagSpec& s : specs) {
      if (s.name == arg) spec = &s;
    }
    if (spec == nullptr) return absl::InvalidArgumentError(absl::StrCat("unknown flag --", arg));
    if (out.values_.count(arg) && !spec->repeated) {
      return absl::InvalidArgumentError(absl::StrCat("flag --", arg, " given twice"));
    }
    std::string value;
    if (!spec->takes_value()) {
      if (inline_value) {
        return absl::InvalidArgumentError(absl::StrCat("flag --", arg, " takes no value"));
      }
    } else if (inline_value) {
      value = *inline_value;
    } else {
      if (k + 1 >= argc) {
        return absl::InvalidArgumentError(absl::StrCat("flag --", arg, " needs a value"));
      }
      value = argv[++k];
    }
    out.all_values_[std::string(arg)].push_back(value);
    out.values_.emplace(std::string(arg), std::move(value));
  }
  return out;
}

std::vector<std::string> ParsedFlags::GetAll(absl::string_view name) const {
  auto it = all_values_.find(name);
  return it == all_values_.end() ? std::vector<std::string>{} : it->second;
}

bool ParsedFlags::Has(absl::string_view name) const { return values_.find(name) != values_.end(); }

std::optional<std::string> ParsedFlags::Get(absl::string_view name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

absl::StatusOr<std::string> ParsedFlags::GetRequired(absl::string_view name) const {
  auto v = Get(name);
  if (!v) return absl::InvalidArgumentError(absl::StrCat("missing required flag --", name));
  if (v->empty()) return absl::InvalidArgumentError(absl::StrCat("flag --", name, " is empty"));
  return *v;
}

absl::StatusOr<double> ParsedFlags::GetDouble(absl::string_view name, double default_value) const {
  auto v = Get(name);
  if (!v) return default_value;
  double d = 0;
  if (!absl::SimpleAtod(*v, &d) || !std::isfinite(d)) {
    return absl::InvalidArgumentError(
        absl::StrCat("flag --", name, ": '", *v, "' is not a finite number"));
  }
  return d;
}

absl::StatusOr<int64_t> ParsedFlags::GetInt(absl::string_view name, int64_t default_value) const {
  auto v = Get(name);
  if (!v) return default_value;
  int64_t i = 0;
  if (!absl::SimpleAtoi(*v, &i)) {
    return absl::InvalidArgumentError(
        absl::StrCat("flag --", name, ": '", *v, "' is not an integer"));
  }
  return i;
}

std::string FlagHelp(const std::vector<FlagSpec>& specs) {
  std::string out;
  for (const FlagSpec& s : specs) {
    std::string left = absl::StrCat("  --", s.name, s.value_name.empty() ? "" : " ", s.value_name);
    if (left.size() < 24) left.resize(24, ' ');
    absl::StrAppend(&out, left, " ", s.help, "\n");
  }
  return out;
}

}  // namespace dpnav::cli
