#include "client/cli_server/connection_flags.h"

#include <cmath>
#include <cstdlib>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace dpnav::cli {

std::vector<FlagSpec> ConnectionFlagSpecs() {
  return {
      {"tls-ca", "FILE", "PEM roots for the server's certificate (turns TLS on)"},
      {"tls-cert", "FILE", "client certificate chain, PEM (mutual TLS)"},
      {"tls-key", "FILE", "client private key, PEM (mutual TLS)"},
      {"tls-server-name", "NAME", "name to check in the server's certificate"},
      {"token", "TOKEN", "bearer token (default: $DPNAV_TOKEN)"},
      {"deadline-ms", "MS", "deadline of each call (default 30000)"},
  };
}

absl::StatusOr<ClientOptions> ConnectionOptions(const ParsedFlags& flags,
                                                const std::string& target) {
  ClientOptions options;
  options.target = target;
  if (target.empty()) return absl::InvalidArgumentError("empty server address");
  const bool tls = flags.Has("tls-ca") || flags.Has("tls-cert") || flags.Has("tls-key") ||
                   flags.Has("tls-server-name");
  if (tls) {
    auto t =
        TlsOptions::FromFiles(flags.Get("tls-ca").value_or(""), flags.Get("tls-cert").value_or(""),
                              flags.Get("tls-key").value_or(""));
    if (!t.ok()) return t.status();
    options.tls = *std::move(t);
    options.tls.server_name_override = flags.Get("tls-server-name").value_or("");
    if (options.tls.client_cert_pem.empty() != options.tls.client_key_pem.empty()) {
      return absl::InvalidArgumentError("--tls-cert and --tls-key go together");
    }
  }
  if (auto token = flags.Get("token")) {
    options.bearer_token = *token;
  } else if (const char* env = std::getenv("DPNAV_TOKEN"); env != nullptr) {
    options.bearer_token = env;
  }
  auto deadline = flags.GetInt("deadline-ms", 30000);
  if (!deadline.ok()) return deadline.status();
  if (*deadline < 1 || *deadline > int64_t{86400} * 1000) {
    return absl::InvalidArgumentError(
        absl::StrCat("--deadline-ms must be in [1, 86400000], got ", *deadline));
  }
  options.default_deadline = absl::Milliseconds(*deadline);
  return options;
}

absl::StatusOr<v1::Point> ParsePointFlag(absl::string_view flag, absl::string_view text) {
  std::vector<absl::string_view> parts = absl::StrSplit(text, ',');
  double x = 0, y = 0;
  if (parts.size() != 2 || !absl::SimpleAtod(absl::StripAsciiWhitespace(parts[0]), &x) ||
      !absl::SimpleAtod(absl::StripAsciiWhitespace(parts[1]), &y) || !std::isfinite(x) ||
      !std::isfinite(y)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--", flag, " wants X,Y (two finite numbers), got '", text, "'"));
  }
  v1::Point p;
  p.set_x(x);
  p.set_y(y);
  return p;
}

}  // namespace dpnav::cli
