// The fixture of the CLI tests that run the real `dpnav` binary against an
// in-process server on loopback: the server started, the bundled warehouse
// map registered through the CLI itself (`id_`), and Dpnav() running the
// binary with --server. One fixture object per test: not shared across
// threads.
#ifndef DPNAV_TESTS_CLI_CLI_LOOPBACK_FIXTURE_H_
#define DPNAV_TESTS_CLI_CLI_LOOPBACK_FIXTURE_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/strings/strip.h"
#include "gtest/gtest.h"
#include "server/server.h"
#include "tests/client/client_test_util.h"

namespace dpnav::testing {

class CliLoopbackTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = StartLoopbackServer({});
    ASSERT_NE(server_, nullptr);
    auto r = Dpnav({"register", SourcePath("examples/maps/warehouse.json")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    id_ = std::string(absl::StripTrailingAsciiWhitespace(r.out));
  }

  // `dpnav --server ADDR args...`.
  CommandResult Dpnav(std::vector<std::string> args) {
    args.insert(args.begin(), {CliBinary(), "--server", server_->address()});
    return RunCommand(args);
  }

  std::unique_ptr<server::Server> server_;
  std::string id_;
  TempDir dir_;
};

}  // namespace dpnav::testing

#endif  // DPNAV_TESTS_CLI_CLI_LOOPBACK_FIXTURE_H_
