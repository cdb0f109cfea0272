// list_maps: lists the maps a dpnav server holds, through dpnav::Client from
// an installed dpnav (find_package(dpnav) + dpnav::client).
//   list_maps [TARGET]   (default 127.0.0.1:50051)
#include <cstdio>

#include "dpnav/client.h"

int main(int argc, char** argv) {
  dpnav::ClientOptions options;
  options.target = argc > 1 ? argv[1] : "127.0.0.1:50051";
  options.default_deadline = absl::Seconds(10);
  auto client = dpnav::Client::Create(options);
  if (!client.ok()) {
    std::fprintf(stderr, "list_maps: %s\n", client.status().ToString().c_str());
    return 2;
  }
  auto maps = (*client)->ListMaps();
  if (!maps.ok()) {
    std::fprintf(stderr, "list_maps: %s\n", maps.status().ToString().c_str());
    return 1;
  }
  std::printf("%d map(s)\n", maps->maps_size());
  for (const auto& m : maps->maps()) {
    std::printf("%s %s %s\n", m.map_id().c_str(), m.name().c_str(), m.kind().c_str());
  }
  return 0;
}
