// Test names for the rows of table-driven (TEST_P) tests, so that ctest lists
// and reports each row by what it checks: a row's description with every run
// of characters gtest does not allow in a name (anything but letters, digits
// and '_') made into one '_'. gtest refuses two rows with the same name, so a
// table cannot silently hide a row behind another. Pure: thread-safe.
#ifndef DPNAV_TESTS_TESTING_PARAM_NAME_H_
#define DPNAV_TESTS_TESTING_PARAM_NAME_H_

#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/string_view.h"

namespace dpnav::testing {

// "W = 16" -> "W_16"; "raster over --max-map-cells (0.01)" ->
// "raster_over_max_map_cells_0_01"; "" -> "row".
inline std::string ParamTestName(absl::string_view description) {
  std::string name;
  bool gap = false;
  for (const char c : description) {
    if (absl::ascii_isalnum(static_cast<unsigned char>(c))) {
      if (gap && !name.empty()) name.push_back('_');
      name.push_back(c);
      gap = false;
    } else {
      gap = true;
    }
  }
  return name.empty() ? "row" : name;
}

}  // namespace dpnav::testing

#endif  // DPNAV_TESTS_TESTING_PARAM_NAME_H_
