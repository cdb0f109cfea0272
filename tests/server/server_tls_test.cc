// TLS and mutual TLS: certificates are made with the openssl command at test
// time (a CA, a server certificate for localhost / 127.0.0.1, a client
// certificate, and a second CA whose client certificate must be refused).
#include <cstdlib>

#include "gtest/gtest.h"
#include "tests/server/server_test_util.h"

namespace dpnav::server {
namespace {

using namespace testing;  // NOLINT: the test helpers.

class ServerTls : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(TempDir("tls"));
    const std::string d = *dir_;
    const std::string ec = "-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes";
    auto run = [](const std::string& cmd) {
      return std::system((cmd + " >/dev/null 2>&1").c_str()) == 0;
    };
    ok_ = run("command -v openssl");
    for (const std::string ca : {"ca", "other_ca"}) {
      ok_ = ok_ && run(absl::StrCat("openssl req -x509 ", ec, " -days 2 -subj /CN=dpnav-test-", ca,
                                    " -keyout ", d, "/", ca, ".key -out ", d, "/", ca, ".pem"));
    }
    std::ofstream(d + "/server.ext") << "subjectAltName=DNS:localhost,IP:127.0.0.1\n";
    struct Leaf {
      const char* name;
      const char* ca;
    };
    for (const Leaf leaf :
         {Leaf{"server", "ca"}, Leaf{"client", "ca"}, Leaf{"intruder", "other_ca"}}) {
      const std::string n = absl::StrCat(d, "/", leaf.name);
      const std::string ca = absl::StrCat(d, "/", leaf.ca);
      ok_ = ok_ &&
            run(absl::StrCat("openssl req ", ec, " -subj /CN=",
                             std::string(leaf.name) == "server" ? "localhost" : leaf.name,
                             " -keyout ", n, ".key -out ", n, ".csr")) &&
            run(absl::StrCat("openssl x509 -req -days 2 -in ", n, ".csr -CA ", ca, ".pem -CAkey ",
                             ca, ".key -CAcreateserial -out ", n, ".pem",
                             std::string(leaf.name) == "server"
                                 ? absl::StrCat(" -extfile ", d, "/server.ext")
                                 : std::string()));
    }
  }
  static void TearDownTestSuite() { delete dir_; }

  void SetUp() override {
    if (!ok_) GTEST_SKIP() << "openssl could not make test certificates";
  }

  static std::string Path(const std::string& name) { return *dir_ + "/" + name; }

  // A client over TLS trusting the test CA, optionally with a certificate.
  static std::unique_ptr<v1::PathPlanner::Stub> TlsStub(int port, const std::string& client) {
    grpc::SslCredentialsOptions o;
    o.pem_root_certs = ReadFile(Path("ca.pem"));
    if (!client.empty()) {
      o.pem_private_key = ReadFile(Path(client + ".key"));
      o.pem_cert_chain = ReadFile(Path(client + ".pem"));
    }
    grpc::ChannelArguments args;
    args.SetSslTargetNameOverride("localhost");
    return v1::PathPlanner::NewStub(
        grpc::CreateCustomChannel(absl::StrCat("127.0.0.1:", port), grpc::SslCredentials(o), args));
  }

  static grpc::Status Ping(v1::PathPlanner::Stub& stub) {
    v1::PingResponse r;
    auto ctx = Ctx(absl::Seconds(5));
    return stub.Ping(ctx.get(), {}, &r);
  }

  static std::string* dir_;
  static bool ok_;
};

std::string* ServerTls::dir_ = nullptr;
bool ServerTls::ok_ = false;

TEST_F(ServerTls, ServesOverTlsOnly) {
  ServerOptions o = TestOptions();
  o.tls_cert = Path("server.pem");
  o.tls_key = Path("server.key");
  auto server = StartServer(o);
  EXPECT_TRUE(Ping(*TlsStub(server->port(), "")).ok());
  auto plain = Stub(server->address());
  EXPECT_EQ(Ping(*plain).error_code(), grpc::StatusCode::UNAVAILABLE);
  // Planning works over TLS like over plaintext.
  auto stub = TlsStub(server->port(), "");
  const std::string id = MustRegister(*stub, RectWorldMap());
  v1::PlanPathResponse plan;
  auto ctx = Ctx();
  ASSERT_TRUE(stub->PlanPath(ctx.get(), PlanRequest(id, P(10, 50), P(90, 50)), &plan).ok());
  EXPECT_EQ(plan.outcome(), v1::OUTCOME_OK);
}

TEST_F(ServerTls, MutualTlsRequiresAClientCertificateFromTheCa) {
  ServerOptions o = TestOptions();
  o.tls_cert = Path("server.pem");
  o.tls_key = Path("server.key");
  o.tls_client_ca = Path("ca.pem");
  auto server = StartServer(o);
  EXPECT_TRUE(Ping(*TlsStub(server->port(), "client")).ok());
  EXPECT_FALSE(Ping(*TlsStub(server->port(), "")).ok());
  EXPECT_FALSE(Ping(*TlsStub(server->port(), "intruder")).ok());
}

TEST_F(ServerTls, RefusesIncompleteOrUnreadableConfiguration) {
  ServerOptions o = TestOptions();
  o.tls_cert = Path("server.pem");
  EXPECT_EQ(Server(o).Start().code(), absl::StatusCode::kInvalidArgument);  // No key.
  o.tls_key = Path("missing.key");
  EXPECT_EQ(Server(o).Start().code(), absl::StatusCode::kInvalidArgument);
  ServerOptions ca_only = TestOptions();
  ca_only.tls_client_ca = Path("ca.pem");
  EXPECT_EQ(Server(ca_only).Start().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace dpnav::server
